#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "inputs_sequence.h"
#include "matchers/factory.h"
#include "stage2/refine/presets.h"
#include "stage2/refine/refiner_model.h"
#include "stage2/refine/refiner_stage.h"

namespace matchloc::stage2 {
namespace {

namespace fs = std::filesystem;

// Records what it is given and answers a fixed pose: what the stage does with a model's answer
// is checked without LibTorch.
class FixedRefiner final : public PoseRefiner {
 public:
  FixedRefiner(Pose answer, std::vector<PairSample>* seen) : answer_(answer), seen_(seen) {}
  std::size_t members() const override { return 1; }
  Pose refine(const PairSample& sample) override {
    seen_->push_back(sample);
    return answer_;
  }

 private:
  Pose answer_;
  std::vector<PairSample>* seen_;
};

// Stage 1 and the refiner alone: no bundle adjustment after them amends the refined poses.
OdometryOptions stage1_only() {
  OdometryOptions options;
  options.bundle.mode = BundleMode::off;
  return options;
}

// The stage of a refiner that answers `answer` for every pair, on 96 x 64 inputs.
RefinerStage fixed_stage(const Pose& answer, std::vector<PairSample>& seen, RefinerUse use) {
  PairInputOptions inputs;
  inputs.size = {96, 64};
  return RefinerStage(std::make_unique<FixedRefiner>(answer, &seen), inputs, 0.0, use);
}

// A rotation of 0.1 rad and a translation of about 3 m forward (along -z, as stage 1's are).
Pose fixed_answer() {
  return {Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitY()).toRotationMatrix(),
          Eigen::Vector3d(0.5, -0.2, -3.0)};
}

TEST(RefinerStage, ReplacesEveryPairsPoseWithTheModelsOnTheTrainingInputs) {
  const io::Sequence& sequence = testing::inputs_sequence();
  const Pose answer{Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.1, -0.2, -3.0)};
  std::vector<PairSample> seen;
  PairInputOptions inputs;
  inputs.size = {96, 64};
  const RefinerStage stage(std::make_unique<FixedRefiner>(answer, &seen), inputs, 0.0);
  const auto matcher = make_matcher("sift");
  const OdometryResult refined = run_odometry(sequence, *matcher, stage1_only(), {&stage});
  const OdometryResult plain = run_odometry(sequence, *matcher, stage1_only());
  // The model saw each pair once, made as for training (the same inputs, the same stage 1).
  const PairInputs training = build_pair_inputs(sequence, *matcher, {}, inputs);
  ASSERT_EQ(seen.size(), sequence.frames.size() - 1);
  ASSERT_EQ(refined.pairs.size(), seen.size());
  for (std::size_t i = 0; i < seen.size(); ++i) {
    const PairSample& model_input = seen[i];
    const PairSample& trained_on = training.pairs[i].sample;
    EXPECT_EQ(model_input.image_a.size(), cv::Size(96, 64));
    EXPECT_EQ(cv::norm(model_input.image_b, trained_on.image_b, cv::NORM_INF), 0);
    EXPECT_EQ(cv::norm(model_input.depth_a, trained_on.depth_a, cv::NORM_INF), 0);
    EXPECT_NEAR(model_input.dt, trained_on.dt, 1e-12);
    EXPECT_LT((model_input.stage1.t - plain.pairs[i].pose.pose.t).norm(), 1e-12);
    EXPECT_LT((refined.pairs[i].pose.pose.t - answer.t).norm(), 1e-12) << "pair " << i;
    EXPECT_EQ(refined.pairs[i].amended_by, std::vector<std::string>{"refiner"});
    EXPECT_EQ(refined.pairs[i].pose.path, plain.pairs[i].pose.path);
  }
  // The trajectory is built from the refined poses.
  EXPECT_GT((refined.trajectory.poses.back().t - plain.trajectory.poses.back().t).norm(), 1e-3);
}

TEST(RefinerStage, MagnitudeUseKeepsWhatStageOneMeasured) {
  const io::Sequence& sequence = testing::inputs_sequence();
  const Pose answer = fixed_answer();
  std::vector<PairSample> seen;
  const RefinerStage stage = fixed_stage(answer, seen, RefinerUse::magnitude);
  const auto matcher = make_matcher("sift");
  const OdometryResult refined = run_odometry(sequence, *matcher, stage1_only(), {&stage});
  const OdometryResult plain = run_odometry(sequence, *matcher, stage1_only());
  int essential = 0;
  for (std::size_t i = 0; i < refined.pairs.size(); ++i) {
    const PairReport& r = refined.pairs[i];
    const Pose& stage1 = plain.pairs[i].pose.pose;
    if (r.pose.path == PosePath::essential) {
      ++essential;
      const Eigen::Vector3d& d = r.two_view.geometry->direction;
      EXPECT_LT((r.pose.pose.R - stage1.R).norm(), 1e-12) << "pair " << i;
      EXPECT_LT((r.pose.pose.t - std::max(0.0, answer.t.dot(d)) * d).norm(), 1e-12);
      EXPECT_GT(r.pose.pose.t.norm(), 1.0);  // the refined length, not zero
    } else if (!r.two_view.geometry) {
      EXPECT_LT((r.pose.pose.R - answer.R).norm(), 1e-12) << "pair " << i;
      EXPECT_LT((r.pose.pose.t - answer.t).norm(), 1e-12);
    }
  }
  EXPECT_GE(essential, 3);
  EXPECT_EQ(parse_refiner_use("pose"), RefinerUse::pose);
  EXPECT_THROW(parse_refiner_use("rotation"), InputError);
}

// Also where nothing was measured: every pair's few matches below min_confident_matches, so the
// heuristics' rotations and assumed headings stand (`magnitude` would take the model's there).
TEST(RefinerStage, LengthUseKeepsStageOnesRotationAndDirectionEverywhere) {
  const io::Sequence& sequence = testing::inputs_sequence();
  const Pose answer = fixed_answer();
  std::vector<PairSample> seen;
  const RefinerStage stage = fixed_stage(answer, seen, RefinerUse::length);
  const auto matcher = make_matcher("sift");
  OdometryOptions unmeasured = stage1_only();
  unmeasured.two_view.min_confident_matches = 1000000;
  for (const OdometryOptions& options : {stage1_only(), unmeasured}) {
    const OdometryResult refined = run_odometry(sequence, *matcher, options, {&stage});
    const OdometryResult plain = run_odometry(sequence, *matcher, options);
    ASSERT_EQ(refined.pairs.size(), plain.pairs.size());
    int scaled = 0;
    for (std::size_t i = 0; i < refined.pairs.size(); ++i) {
      const Pose& r = refined.pairs[i].pose.pose;
      const Pose& stage1 = plain.pairs[i].pose.pose;
      EXPECT_LT((r.R - stage1.R).norm(), 1e-12) << "pair " << i;
      if (stage1.t.norm() == 0) continue;
      const Eigen::Vector3d d = stage1.t.normalized();
      EXPECT_LT((r.t - std::max(0.0, answer.t.dot(d)) * d).norm(), 1e-12) << "pair " << i;
      if (r.t.norm() > 1) ++scaled;
    }
    EXPECT_GE(scaled, 3);
  }
  EXPECT_EQ(parse_refiner_use("length"), RefinerUse::length);
  EXPECT_EQ(to_string(RefinerUse::length), "length");
}

TEST(TrainPresets, AreValidAndUnknownNamesListTheKnownOnes) {
  for (const TrainPreset& preset : train_presets()) EXPECT_NO_THROW(preset.validate());
  EXPECT_EQ(train_preset("quick").name, "quick");
  try {
    train_preset("huge");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("quick"), std::string::npos) << e.what();
  }
  TrainPreset bad = train_preset("smoke");
  bad.epochs = 0;
  EXPECT_THROW(bad.validate(), InputError);
}

TEST(RefinerDescription, RoundTripsAndRefusesChangedWeightsOrUnknownKeys) {
  const fs::path dir = testing::temp_dir("refiner-description");
  std::ofstream(dir / "model.safetensors") << "weights";
  RefinerDescription d;
  d.model = "model.safetensors";
  d.weights = {{"model.safetensors", ""}};
  d.inputs.size = {208, 64};
  d.inputs.steps = {1, 3};
  d.inputs.flow = "dis";
  d.inputs.flow_densify.cell_px = 5;
  d.stage1 = {{"matcher", {{"name", "orb"}}}};
  d.training = {{"seed", 7}};
  write_refiner_description(dir.string(), d);
  const RefinerDescription back = read_refiner_description(dir.string());
  EXPECT_EQ(back.model, d.model);
  EXPECT_EQ(to_json(back.inputs), to_json(d.inputs));
  EXPECT_EQ(back.stage1, d.stage1);
  EXPECT_EQ(back.training, d.training);
  ASSERT_EQ(back.weights.size(), 1u);
  EXPECT_EQ(back.weights[0].second.size(), 64u);  // SHA-256 in hex

  std::ofstream(dir / "model.safetensors") << "other weights";
  EXPECT_THROW(read_refiner_description(dir.string()), InputError);
  EXPECT_THROW(read_refiner_description((dir / "none").string()), InputError);

  nlohmann::json inputs = to_json(d.inputs);
  inputs["dpeth"] = "none";
  try {
    pair_input_options_from_json(inputs, "x.json");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("dpeth"), std::string::npos) << e.what();
  }
  inputs = to_json(d.inputs);
  inputs["flow"] = "lidar";
  EXPECT_THROW(pair_input_options_from_json(inputs, "x.json"), InputError);
}

}  // namespace
}  // namespace matchloc::stage2
