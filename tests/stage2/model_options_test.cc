// The refiner's options (validate(), JSON) and the quaternion helpers: plain C++ parts.
#include <gtest/gtest.h>

#include <cmath>

#include "stage2/model/quaternion.h"
#include "stage2/model/refiner_options.h"
#include "support/input_error.h"

namespace matchloc::stage2 {
namespace {

using matchloc::testing::expect_input_error;

template <typename Change>
void expect_bad_option(Change&& change, std::initializer_list<std::string> parts) {
  RefinerOptions options;
  change(options);
  expect_input_error([&] { options.validate(); }, parts);
}

TEST(Stage2ModelOptions, DefaultsAreValid) {
  EXPECT_NO_THROW(RefinerOptions().validate());
  EXPECT_NO_THROW(PoseLossOptions().validate());
}

TEST(Stage2ModelOptions, ValidateNamesTheBadOption) {
  expect_bad_option([](RefinerOptions& o) { o.encoder = "vgg16"; },
                    {"encoder 'vgg16'", "resnet18, resnet34, efficientnet-b0"});
  expect_bad_option([](RefinerOptions& o) { o.in_channels = 0; }, {"in_channels"});
  expect_bad_option([](RefinerOptions& o) { o.image_channels = 5; }, {"image_channels"});
  expect_bad_option(
      [](RefinerOptions& o) {
        o.use_stage1_pose = false;
        o.stage1_pose_to_head = true;
      },
      {"stage1_pose_to_head"});
  expect_bad_option([](RefinerOptions& o) { o.head_hidden = {64, 0}; }, {"head_hidden"});
  expect_bad_option([](RefinerOptions& o) { o.encoder_init = "imagenet"; },
                    {"encoder_init 'imagenet'", "scratch, loftr"});
  expect_bad_option(
      [](RefinerOptions& o) {
        o.encoder = "efficientnet-b0";
        o.encoder_init = "loftr";
        o.encoder_init_weights = "x.safetensors";
      },
      {"encoder_init 'loftr'", "ResNet"});
  expect_bad_option([](RefinerOptions& o) { o.encoder_init = "loftr"; }, {"encoder_init_weights"});
  expect_bad_option([](RefinerOptions& o) { o.stochastic_depth = 1.0; }, {"stochastic_depth"});
  PoseLossOptions loss;
  loss.eps = 0;
  expect_input_error([&] { loss.validate(); }, {"eps"});
  loss = {};
  loss.beta = -1;
  expect_input_error([&] { loss.validate(); }, {"beta"});
}

TEST(Stage2ModelOptions, JsonRoundTripAndErrors) {
  RefinerOptions options;
  options.encoder = "resnet34";
  options.in_channels = 11;
  options.use_stage1_pose = false;
  options.stage1_pose_to_head = false;
  options.log_scalar_part = true;
  options.head_hidden = {128, 32};
  options.stochastic_depth = 0.1;
  const RefinerOptions back = RefinerOptions::from_json(options.to_json(), "test");
  EXPECT_EQ(back.to_json(), options.to_json());
  EXPECT_EQ(back.head_hidden, options.head_hidden);
  expect_input_error([] { RefinerOptions::from_json(R"({"encodr": "resnet18"})", "f.json"); },
                     {"f.json", "encodr"});
  expect_input_error([] { RefinerOptions::from_json(R"({"in_channels": "nine"})", "f.json"); },
                     {"f.json"});
  expect_input_error([] { RefinerOptions::from_json(R"({"in_channels": 1})", "f.json"); },
                     {"f.json", "image_channels"});
}

TEST(Stage2ModelQuaternion, ScalarFirstAndRoundTrip) {
  const Eigen::Vector3d axis = Eigen::Vector3d(1, -2, 0.5).normalized();
  const double angle = 0.7;
  const Eigen::Vector4d q = quaternion_wxyz_from_rotation(rotation_about(axis, angle));
  EXPECT_NEAR(q[0], std::cos(angle / 2), 1e-12);
  EXPECT_LT((q.tail<3>() - std::sin(angle / 2) * axis).norm(), 1e-12);
  // A rotation near pi keeps w >= 0.
  EXPECT_GE(quaternion_wxyz_from_rotation(rotation_about(axis, 3.1))[0], 0.0);
  EXPECT_LT((rotation_from_quaternion_wxyz(2 * q) - rotation_about(axis, angle)).norm(), 1e-12);
  expect_input_error([] { rotation_from_quaternion_wxyz(Eigen::Vector4d::Zero()); }, {"length 0"});

  const Pose pose = Pose::from_quaternion(Eigen::Quaterniond(q[0], q[1], q[2], q[3]),
                                          Eigen::Vector3d(0.1, -0.2, 1.5));
  const PoseVector vector = pose_vector_from_pose(pose);
  EXPECT_EQ(vector[0], 0.1);
  EXPECT_EQ(vector[2], 1.5);
  const Pose back = pose_from_pose_vector(vector);
  EXPECT_LT((back.R - pose.R).norm(), 1e-12);
  EXPECT_LT((back.t - pose.t).norm(), 1e-15);
}

}  // namespace
}  // namespace matchloc::stage2
