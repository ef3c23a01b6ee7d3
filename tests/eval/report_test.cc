#include "eval/report.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "support/shared_data.h"

namespace matchloc::eval {
namespace {

// A car-like path on the x-z ground plane of the first camera, turning, with stamps 1 s apart
// and a name per pose.
Trajectory curved_path(std::size_t n, const std::string& id) {
  Trajectory trajectory;
  trajectory.id = id;
  for (std::size_t i = 0; i < n; ++i) {
    const double heading = 0.08 * i;
    Pose pose;
    pose.R = rotation_about(Eigen::Vector3d::UnitY(), heading);
    pose.t = Eigen::Vector3d(30 * std::sin(0.05 * i), 0.3 * std::sin(0.3 * i), 4.0 * i);
    trajectory.poses.push_back(pose);
    trajectory.stamps.push_back(100.0 + i);
    trajectory.names.push_back(id + "_" + std::to_string(i) + ".jpg");
  }
  return trajectory;
}

// The same motion in another world frame and at half the scale, as a monocular estimate.
Trajectory scaled_and_moved(const Trajectory& truth, double scale) {
  Trajectory estimate = truth;
  const Pose world{rotation_about(Eigen::Vector3d(0.2, 1, 0.1), 0.7), Eigen::Vector3d(3, -1, 2)};
  for (Pose& pose : estimate.poses) {
    pose.t *= scale;
    pose = world * pose;
  }
  return estimate;
}

const ApeResult& ape_with(const TrajectoryEval& t, Alignment alignment) {
  for (const ApeResult& ape : t.ape) {
    if (ape.alignment == alignment) return ape;
  }
  throw std::runtime_error("no APE with " + to_string(alignment));
}

TEST(Evaluate, MonocularEstimateIsExactAfterSim3Only) {
  const Trajectory truth = curved_path(40, "1");
  const EvalReport report = evaluate({truth}, {scaled_and_moved(truth, 0.5)}, EvalOptions{});
  ASSERT_EQ(report.trajectories.size(), 1u);
  const TrajectoryEval& t = report.trajectories[0];
  EXPECT_EQ(t.matched_by, PoseMatching::by_name);
  EXPECT_EQ(t.matched_poses, 40u);
  EXPECT_TRUE(t.notes.empty());
  EXPECT_LT(t.challenge.rotation_rad, 1e-7);  // relative rotations do not see scale or frame
  EXPECT_GT(t.challenge.translation_m, 1.0);  // half of ~4 m steps is missing
  EXPECT_LT(ape_with(t, Alignment::sim3).translation_m.max, 1e-9);
  EXPECT_NEAR(ape_with(t, Alignment::sim3).scale, 2.0, 1e-9);
  EXPECT_LT(ape_with(t, Alignment::sim3).rotation_deg.max, 1e-6);
  EXPECT_GT(ape_with(t, Alignment::se3).translation_m.rmse, 1.0);
  EXPECT_GT(ape_with(t, Alignment::none).rotation_deg.min, 10.0);  // a different world frame
  ASSERT_EQ(t.rpe.size(), 2u);
  EXPECT_EQ(t.rpe[0].alignment, Alignment::none);
  EXPECT_GT(t.rpe[0].translation_m.mean, 1.0);
  EXPECT_EQ(t.rpe[1].alignment, Alignment::sim3);
  EXPECT_LT(t.rpe[1].translation_m.max, 1e-9);
  EXPECT_EQ(t.rpe[1].pairs, 39u);
  EXPECT_EQ(report.rotation_rad, t.challenge.rotation_rad);
}

TEST(Evaluate, TrajectoriesPairByIdAndTheMetricIsTheirMean) {
  const Trajectory a = curved_path(10, "A"), b = curved_path(12, "B"), c = curved_path(5, "C");
  // Only b has an error: 1 m added to one pose's position moves two relative motions by 1 m.
  Trajectory b_estimate = b;
  b_estimate.poses[6].t.x() += 1.0;
  const EvalReport report = evaluate({a, b, c}, {b_estimate, a}, EvalOptions{});
  ASSERT_EQ(report.trajectories.size(), 2u);
  EXPECT_EQ(report.trajectories[0].id, "B");
  EXPECT_EQ(report.trajectories[1].id, "A");
  EXPECT_EQ(report.unevaluated_ids, (std::vector<std::string>{"C"}));
  EXPECT_NEAR(report.trajectories[0].challenge.translation_m, 2.0 / 11, 1e-12);
  EXPECT_NEAR(report.trajectories[1].challenge.translation_m, 0.0, 1e-12);
  EXPECT_NEAR(report.translation_m, 1.0 / 11, 1e-12);

  Trajectory unknown = a;
  unknown.id = "Z";
  try {
    evaluate({a, b}, {unknown}, EvalOptions{});
    ADD_FAILURE() << "an estimate of an unknown trajectory was accepted";
  } catch (const InputError& error) {
    EXPECT_NE(
        std::string(error.what()).find("'Z' has no ground truth of that id (ground truth: A, B)"),
        std::string::npos)
        << error.what();
  }
}

TEST(Evaluate, AsingleTrajectoryOnEachSidePairsWhateverItsId) {
  const Trajectory truth = curved_path(6, "7");
  Trajectory estimate = truth;
  estimate.id.clear();
  estimate.names.clear();  // as read from TUM: matched by timestamp
  const EvalReport report = evaluate({truth}, {estimate}, EvalOptions{});
  EXPECT_EQ(report.trajectories.at(0).id, "7");
  EXPECT_EQ(report.trajectories[0].matched_by, PoseMatching::by_timestamp);
}

TEST(Evaluate, PartialEstimatesAndDegenerateShapesAreNotedNotHidden) {
  Trajectory truth;
  for (int i = 0; i < 8; ++i) {
    truth.poses.push_back(Pose{Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, 2.0 * i)});
    truth.stamps.push_back(i);
  }
  Trajectory estimate = truth;
  estimate.poses.resize(5);
  estimate.stamps.resize(5);
  EvalOptions options;
  options.rpe.delta = 100;
  options.rpe.unit = DeltaUnit::metres;
  const EvalReport report = evaluate({truth}, {estimate}, options);
  const TrajectoryEval& t = report.trajectories.at(0);
  EXPECT_EQ(t.matched_poses, 5u);
  ASSERT_EQ(t.ape.size(), 1u);  // a straight line cannot be aligned
  EXPECT_EQ(t.ape[0].alignment, Alignment::none);
  EXPECT_TRUE(t.rpe.empty());
  const std::string table = format_table(report);
  for (const char* expected :
       {"3 of 8 ground-truth poses have no estimate", "SE(3) alignment impossible",
        "Sim(3) alignment impossible", "RPE (none): no pair of poses 100 m apart"}) {
    EXPECT_NE(table.find(expected), std::string::npos) << expected << "\n" << table;
  }
}

TEST(Evaluate, BadInput) {
  const Trajectory truth = curved_path(5, "1");
  Trajectory one_pose = truth;
  one_pose.poses.resize(1);
  one_pose.stamps.resize(1);
  one_pose.names.resize(1);
  EXPECT_THROW(evaluate({truth}, {one_pose}, EvalOptions{}), InputError);
  EXPECT_THROW(evaluate({truth}, {}, EvalOptions{}), InputError);
  EXPECT_THROW(evaluate({}, {truth}, EvalOptions{}), InputError);
  EvalOptions fractional;
  fractional.rpe.delta = 2.5;
  EXPECT_THROW(evaluate({truth}, {truth}, fractional), InputError);
}

TEST(EvaluateFiles, KittiIsMatchedByIndexAndCountsMustAgree) {
  const auto dir = matchloc::testing::temp_dir("eval-files-kitti");
  Trajectory truth = curved_path(20, "");
  truth.names.clear();
  const std::string gt = (dir / "gt.txt").string(), pred = (dir / "pred.txt").string();
  io::write_trajectories(gt, {truth}, io::TrajectoryFormat::kitti);
  io::write_trajectories(pred, {scaled_and_moved(truth, 0.25)}, io::TrajectoryFormat::tum);
  const EvalReport report = evaluate_files(gt, pred, EvalOptions{});
  EXPECT_EQ(report.trajectories.at(0).matched_by, PoseMatching::by_index);
  EXPECT_LT(ape_with(report.trajectories[0], Alignment::sim3).translation_m.max, 1e-6);
  EXPECT_EQ(report.estimate_source, pred);

  Trajectory shorter = truth;
  shorter.poses.resize(10);
  shorter.stamps.resize(10);
  io::write_trajectories(pred, {shorter}, io::TrajectoryFormat::kitti);
  try {
    evaluate_files(gt, pred, EvalOptions{});
    ADD_FAILURE() << "KITTI files of different lengths were matched";
  } catch (const InputError& error) {
    const std::string message = error.what();
    EXPECT_EQ(message.rfind(pred + " against " + gt, 0), 0u) << message;
    EXPECT_NE(message.find("the ground truth has 20 poses and the estimate 10"), std::string::npos)
        << message;
  }
  EXPECT_THROW(evaluate_files((dir / "missing.txt").string(), pred, EvalOptions{}), InputError);
}

TEST(EvaluateFiles, ChallengeCsvTableAndJson) {
  const auto dir = matchloc::testing::temp_dir("eval-files-aisg");
  const std::vector<Trajectory> truth = {curved_path(15, "3"), curved_path(9, "4")};
  std::vector<Trajectory> estimate = truth;
  for (Trajectory& t : estimate) t = scaled_and_moved(t, 1.0);
  estimate[1].poses[4].t.y() += 0.5;
  const std::string gt = (dir / "gt.csv").string(), pred = (dir / "pred.csv").string();
  io::write_trajectories(gt, truth, io::TrajectoryFormat::aisg);
  io::write_trajectories(pred, estimate, io::TrajectoryFormat::aisg);
  const EvalReport report = evaluate_files(gt, pred, EvalOptions{});
  ASSERT_EQ(report.trajectories.size(), 2u);
  EXPECT_EQ(report.trajectories[0].matched_by, PoseMatching::by_name);

  const std::string table = format_table(report);
  for (const char* expected :
       {"Trajectory 3: 15 poses matched by name", "Trajectory 4: 9 poses matched by name",
        "R_r = ", " rad", "APE translation [m]", "Sim(3) s=1.000", "APE rotation [deg]",
        "RPE translation [m]", "RPE over delta 1 frame", "mean over 2 trajectories", "monocular",
        "Sim(3)-aligned APE"}) {
    EXPECT_NE(table.find(expected), std::string::npos) << expected << "\n" << table;
  }

  const nlohmann::json json = to_json(report);
  EXPECT_EQ(json["challenge"]["translation_m"].get<double>(), report.translation_m);
  EXPECT_EQ(json["challenge"]["trajectories"].get<int>(), 2);
  const nlohmann::json& second = json["trajectories"][1];
  EXPECT_EQ(second["id"], "4");
  EXPECT_EQ(second["poses"]["matched"].get<int>(), 9);
  EXPECT_EQ(second["ape"]["se3"]["translation_m"]["rmse"].get<double>(),
            ape_with(report.trajectories[1], Alignment::se3).translation_m.rmse);
  EXPECT_EQ(second["rpe"]["sim3"]["pairs"].get<int>(), 8);
  EXPECT_EQ(second["rpe"]["unit"], "frames");
}

TEST(EvaluateFiles, RealKittiGroundTruthAgainstItself) {
  MATCHLOC_REQUIRE_SHARED("data/kitti/poses/07.txt");
  const std::string gt = matchloc::testing::shared_path("data/kitti/poses/07.txt").string();
  const EvalReport report = evaluate_files(gt, gt, EvalOptions{});
  const TrajectoryEval& t = report.trajectories.at(0);
  EXPECT_GT(t.matched_poses, 1000u);
  // The challenge's acos((tr R_E - 1) / 2) turns the ~1e-7 non-orthonormality of KITTI's
  // 7-digit matrices into ~2e-4 rad (acos(1 - e) ~ sqrt(2 e)) even for identical files: a floor
  // to keep in mind against R_r of ~3e-3. Markley's angle (APE/RPE) stays at rounding level.
  EXPECT_GT(t.challenge.rotation_rad, 1e-5);
  EXPECT_LT(t.challenge.rotation_rad, 5e-4);
  EXPECT_LT(t.challenge.translation_m, 1e-9);
  EXPECT_LT(ape_with(t, Alignment::se3).translation_m.max, 1e-9);
  EXPECT_LT(t.rpe.at(0).rotation_deg.max, 1e-9);
}

}  // namespace
}  // namespace matchloc::eval
