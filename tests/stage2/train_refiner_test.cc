// stage2/train: channel stacking, a tiny training run, determinism, kill-and-resume, curves,
// the quaternion average and ensembles, on synthetic 64x32 pairs.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <string>

#include "core/error.h"
#include "stage2/model/quaternion.h"
#include "stage2/model/refiner_network.h"
#include "stage2/train/ensemble.h"
#include "stage2/train/sample_tensors.h"
#include "stage2/train/trainer.h"
#include "support/shared_data.h"

namespace matchloc::stage2 {
namespace {

namespace fs = std::filesystem;

Camera tiny_camera() {
  Camera c;
  c.fx = c.fy = 50;
  c.cx = 32;
  c.cy = 16;
  c.width = 64;
  c.height = 32;
  return c;
}

Pose small_pose(std::mt19937& rng, double scale) {
  std::normal_distribution<double> n(0.0, scale);
  const Eigen::Vector3d axis(n(rng), n(rng), n(rng));
  const Eigen::AngleAxisd aa(axis.norm(), axis.norm() > 0 ? axis.normalized() : axis);
  return Pose::from_quaternion(Eigen::Quaterniond(aa), Eigen::Vector3d(n(rng), n(rng), n(rng)));
}

PairSample synthetic_sample(unsigned seed) {
  std::mt19937 rng(seed);
  PairSample s;
  s.camera = tiny_camera();
  s.image_a = cv::Mat(32, 64, CV_8UC1);
  s.image_b = cv::Mat(32, 64, CV_8UC1);
  cv::randu(s.image_a, 0, 255);
  cv::randu(s.image_b, 0, 255);
  s.depth_a = cv::Mat(32, 64, CV_32F);
  s.depth_b = cv::Mat(32, 64, CV_32F);
  cv::randu(s.depth_a, 1.0, 10.0);
  cv::randu(s.depth_b, 1.0, 10.0);
  s.depth_a.row(0).setTo(0);  // unknown (sky)
  s.flow = cv::Mat(32, 64, CV_32FC2);
  cv::randu(s.flow, -3.0, 3.0);
  s.flow.at<cv::Vec2f>(5, 7) = cv::Vec2f(NAN, NAN);
  s.dt = 1.0;
  s.target = small_pose(rng, 0.2);
  s.stage1 = small_pose(rng, 0.05) * s.target;
  return s;
}

VectorPairDataset synthetic_set(unsigned first, int count) {
  std::vector<PairSample> samples;
  for (int i = 0; i < count; ++i) samples.push_back(synthetic_sample(first + i));
  return VectorPairDataset(std::move(samples));
}

TrainOptions tiny_options() {
  TrainOptions o;
  o.input = InputOptions{};
  o.refiner.encoder = "resnet18";
  o.refiner.in_channels = input_channels(o.input);
  o.refiner.image_channels = o.input.image_channels();
  o.refiner.head_hidden = {16};
  o.epochs = 2;
  o.batch_size = 4;
  o.learning_rate = 1e-3;
  o.seed = 7;
  o.progress = false;
  return o;
}

// Compared with == (gtest would print and diff megabytes of weights on a failure).
std::string file_bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST(Stage2TrainTensors, StacksChannelsInOrderWithTheirScales) {
  PairSample s = synthetic_sample(1);
  s.dt = 2.0;
  InputOptions o;
  o.dt_scale = 4.0;
  const NetworkInput in = to_network_input(s, o);
  ASSERT_EQ(input_channels(o), 8);
  ASSERT_EQ(in.inputs.sizes(), (torch::IntArrayRef{8, 32, 64}));
  const auto at = [&](int c, int y, int x) { return in.inputs[c][y][x].item<float>(); };
  EXPECT_FLOAT_EQ(at(0, 3, 4), s.image_a.at<uchar>(3, 4) / 255.f);
  EXPECT_FLOAT_EQ(at(1, 3, 4), s.image_b.at<uchar>(3, 4) / 255.f);
  // Depth over the median of the known values: the median maps to 1, unknown stays 0.
  std::vector<float> known(s.depth_a.begin<float>(), s.depth_a.end<float>());
  known.erase(std::remove(known.begin(), known.end(), 0.f), known.end());
  std::nth_element(known.begin(), known.begin() + known.size() / 2, known.end());
  EXPECT_FLOAT_EQ(at(2, 3, 4), s.depth_a.at<float>(3, 4) / known[known.size() / 2]);
  EXPECT_EQ(at(2, 0, 4), 0.f);
  EXPECT_FLOAT_EQ(at(4, 3, 4), s.flow.at<cv::Vec2f>(3, 4)[0] / 64.f);
  EXPECT_FLOAT_EQ(at(5, 3, 4), s.flow.at<cv::Vec2f>(3, 4)[1] / 64.f);
  EXPECT_EQ(at(4, 5, 7), 0.f);  // NaN flow -> 0, validity 0
  EXPECT_EQ(at(6, 5, 7), 0.f);
  EXPECT_EQ(at(6, 3, 4), 1.f);
  EXPECT_FLOAT_EQ(at(7, 10, 10), 0.5f);  // dt / dt_scale
  const PoseVector g = pose_vector_from_pose(s.target);
  const PoseVector p = pose_vector_from_pose(s.stage1);
  for (int i = 0; i < 3; ++i) EXPECT_FLOAT_EQ(in.t_gt[i].item<float>(), g[i]);
  for (int i = 0; i < 4; ++i) EXPECT_FLOAT_EQ(in.q_gt[i].item<float>(), g[3 + i]);
  for (int i = 0; i < 7; ++i) EXPECT_FLOAT_EQ(in.stage1_pose[i].item<float>(), p[i]);

  // Color: 3 channels per image (a gray sample replicated), no validity channel.
  InputOptions c;
  c.color = true;
  c.flow_validity_channel = false;
  ASSERT_EQ(input_channels(c), 11);
  const NetworkInput ci = to_network_input(s, c);
  ASSERT_EQ(ci.inputs.size(0), 11);
  EXPECT_FLOAT_EQ(ci.inputs[5][3][4].item<float>(), s.image_b.at<uchar>(3, 4) / 255.f);
  EXPECT_FLOAT_EQ(ci.inputs[10][0][0].item<float>(), 2.f);

  const NetworkInput batch = stack_batch({in, in});
  EXPECT_EQ(batch.inputs.sizes(), (torch::IntArrayRef{2, 8, 32, 64}));
  RefinerOptions wrong;
  wrong.in_channels = 9;
  wrong.image_channels = 1;
  EXPECT_THROW(check_compatible(wrong, o), InputError);
}

TEST(Stage2TrainTrainer, LossDecreasesOnATinySet) {
  const auto train = synthetic_set(100, 8);
  TrainOptions o = tiny_options();
  o.epochs = 6;
  o.augment_enabled = false;
  o.schedule = "constant";
  const auto dir = testing::temp_dir("train-decrease");
  const TrainResult r = train_refiner(o, train, nullptr, dir.string());
  ASSERT_TRUE(r.completed);
  ASSERT_EQ(r.curve.size(), 6u);
  EXPECT_LT(r.curve.back().train_loss, 0.8 * r.curve.front().train_loss);
  EXPECT_TRUE(fs::exists(r.model_path));
}

TEST(Stage2TrainTrainer, SameSeedGivesTheSameWeightsBitForBit) {
  const auto train = synthetic_set(200, 6);
  const auto val = synthetic_set(300, 3);
  TrainOptions o = tiny_options();
  const auto a = testing::temp_dir("train-det-a"), b = testing::temp_dir("train-det-b"),
             c = testing::temp_dir("train-det-c");
  train_refiner(o, train, &val, a.string());
  train_refiner(o, train, &val, b.string());
  EXPECT_TRUE(file_bytes(a / "model.safetensors") == file_bytes(b / "model.safetensors"));
  EXPECT_TRUE(file_bytes(a / "curves.csv") == file_bytes(b / "curves.csv"));
  o.seed = 8;
  train_refiner(o, train, &val, c.string());
  EXPECT_TRUE(file_bytes(a / "model.safetensors") != file_bytes(c / "model.safetensors"));
}

TEST(Stage2TrainTrainer, KilledAndResumedEqualsUninterrupted) {
  const auto train = synthetic_set(400, 6);
  const auto val = synthetic_set(500, 3);
  TrainOptions o = tiny_options();
  o.epochs = 3;
  const auto whole = testing::temp_dir("train-whole"), parts = testing::temp_dir("train-parts");
  train_refiner(o, train, &val, whole.string());

  TrainCallbacks stop_after_first;
  stop_after_first.on_epoch = [](const CurveRow& row) { return row.epoch < 1; };
  const TrainResult first = train_refiner(o, train, &val, parts.string(), stop_after_first);
  ASSERT_FALSE(first.completed);
  ASSERT_EQ(first.curve.size(), 1u);
  EXPECT_FALSE(fs::exists(parts / "model.safetensors"));
  // A half-written checkpoint of the next epoch, as a kill during the write leaves it.
  fs::create_directories(parts / "checkpoints" / "epoch-0002.tmp");
  std::ofstream(parts / "checkpoints" / "epoch-0002.tmp" / "model.safetensors") << "garbage";

  EXPECT_THROW(train_refiner(o, train, &val, parts.string()), InputError);  // not resume
  o.resume = true;
  const TrainResult rest = train_refiner(o, train, &val, parts.string());
  ASSERT_TRUE(rest.completed);
  ASSERT_EQ(rest.curve.size(), 3u);
  EXPECT_TRUE(file_bytes(whole / "model.safetensors") == file_bytes(parts / "model.safetensors"));
  EXPECT_TRUE(file_bytes(whole / "best.safetensors") == file_bytes(parts / "best.safetensors"));
  EXPECT_TRUE(file_bytes(whole / "curves.csv") == file_bytes(parts / "curves.csv"));
}

TEST(Stage2TrainTrainer, WritesOneCurveRowPerEpochAndAPlot) {
  const auto train = synthetic_set(600, 4);
  const auto val = synthetic_set(700, 2);
  TrainOptions o = tiny_options();
  o.epochs = 3;
  std::vector<BatchProgress> progress;
  TrainCallbacks cb;
  cb.on_batch = [&](const BatchProgress& p) { progress.push_back(p); };
  const auto dir = testing::temp_dir("train-curves");
  const TrainResult r = train_refiner(o, train, &val, dir.string(), cb);
  ASSERT_EQ(progress.size(), 3u);  // one batch of 4 per epoch
  EXPECT_EQ(progress.back().epoch, 3);
  EXPECT_EQ(progress.back().eta_seconds, 0.0);
  std::ifstream csv(dir / "curves.csv");
  std::string header, line;
  std::getline(csv, header);
  EXPECT_EQ(header, "epoch,train_loss,train_l_t,train_l_r,val_loss,val_l_t,val_l_r,lr");
  int rows = 0;
  while (std::getline(csv, line))
    if (!line.empty()) ++rows;
  EXPECT_EQ(rows, 3);
  EXPECT_TRUE(std::isfinite(r.curve[2].val_loss));
  const cv::Mat png = cv::imread((dir / "curves.png").string());
  ASSERT_FALSE(png.empty());
  EXPECT_GT(png.cols, 100);
}

TEST(Stage2TrainEnsemble, QuaternionAverage) {
  const Eigen::Vector4d q = Eigen::Vector4d(0.9, 0.1, -0.3, 0.2).normalized();
  const Eigen::Vector4d avg = average_quaternions({q, -q});
  EXPECT_LT((avg - q).norm(), 1e-12);
  const auto about_z = [](double deg) {
    const Eigen::Quaterniond r(Eigen::AngleAxisd(deg * M_PI / 180, Eigen::Vector3d::UnitZ()));
    return Eigen::Vector4d(r.w(), r.x(), r.y(), r.z());
  };
  EXPECT_LT((average_quaternions({about_z(10), about_z(30)}) - about_z(20)).norm(), 1e-12);
  // Sign-invariant: -q of one member changes nothing.
  EXPECT_LT((average_quaternions({about_z(10), -about_z(30)}) - about_z(20)).norm(), 1e-12);
  // Weights pull towards the heavier member; the result has the first member's sign.
  const Eigen::Vector4d w = average_quaternions({-about_z(0), about_z(40)}, {3, 1});
  EXPECT_LT(w[0], 0);
  const double angle = 2 * std::atan2(std::abs(w[3]), std::abs(w[0])) * 180 / M_PI;
  EXPECT_GT(angle, 5);
  EXPECT_LT(angle, 15);
}

TEST(Stage2TrainEnsemble, LoadsTrainedMembersAndAveragesTheirPredictions) {
  const auto train = synthetic_set(800, 4);
  const auto val = synthetic_set(900, 2);
  TrainOptions o = tiny_options();
  o.epochs = 1;
  o.learning_rate = 1e-2;  // members far enough apart for the average to matter
  const auto dir = testing::temp_dir("train-ensemble");
  const auto results = train_ensemble(o, 2, train, &val, dir.string());
  ASSERT_EQ(results.size(), 2u);
  ASSERT_TRUE(fs::exists(dir / "ensemble.json"));
  RefinerModel model = RefinerModel::load(dir.string());
  ASSERT_EQ(model.members(), 2u);

  const PairSample s = val.get(0);
  const NetworkInput in = to_network_input(s, o.input);
  const auto x = in.inputs.unsqueeze(0), p = in.stage1_pose.unsqueeze(0);
  std::vector<Eigen::Vector4d> qs;
  Eigen::Vector3d t_sum = Eigen::Vector3d::Zero();
  for (const auto& r : results) {
    auto net = load_refiner(r.model_path);
    net->eval();
    torch::NoGradGuard guard;
    const RefinedPose out = net->forward(x, p);
    const auto t = out.t.to(torch::kFloat64), q = out.q.to(torch::kFloat64);
    t_sum +=
        Eigen::Vector3d(t[0][0].item<double>(), t[0][1].item<double>(), t[0][2].item<double>());
    qs.emplace_back(q[0][0].item<double>(), q[0][1].item<double>(), q[0][2].item<double>(),
                    q[0][3].item<double>());
  }
  ASSERT_GT((qs[0] - qs[1]).norm(), 1e-6);  // the members differ
  const Eigen::Vector4d q_avg = average_quaternions(qs);
  const Pose refined = model.refine(s);
  EXPECT_LT((refined.t - t_sum / 2).norm(), 1e-5);
  const Eigen::Quaterniond rq = refined.quaternion();
  EXPECT_LT(1 - std::abs(Eigen::Vector4d(rq.w(), rq.x(), rq.y(), rq.z()).dot(q_avg)), 1e-6);

  // One member file loads alone and predicts that member.
  RefinerModel one = RefinerModel::load(results[0].model_path);
  ASSERT_EQ(one.members(), 1u);
  const RefinedPose single = one.predict(x, p);
  EXPECT_NEAR(single.q[0][0].item<double>(), qs[0][0], 1e-6);
}

}  // namespace
}  // namespace matchloc::stage2
