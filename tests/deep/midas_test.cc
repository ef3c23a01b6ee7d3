// MiDaS v2.1 small against the original Python code's tensors (../shared/refvectors/
// midas-small-random, on its seeded random weights; bounds from its README), the public depth
// estimator, and strict weight loading.
#include "deep/midas/midas.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "deep/midas/midas_net.h"
#include "deep/runtime.h"
#include "support/input_error.h"
#include "support/npy.h"
#include "support/shared_data.h"

namespace matchloc::deep::midas {
namespace {

using matchloc::testing::shared_path;

// The reference tensors and the weights they were computed with (../shared).
const std::string kReference = "refvectors/midas-small-random/";
const std::string kIndex = kReference + "index.json";

std::string weights_file() {
  return shared_path("models/midas-small-random/midas_v21_small_256_random_q8.safetensors")
      .string();
}

// The .npy called `name` of the reference folder, as a float tensor of its shape.
torch::Tensor reference(const std::string& name) {
  const auto array = matchloc::testing::read_npy(shared_path(kReference + name + ".npy").string());
  return torch::tensor(array.values, torch::kFloat64).view(array.shape).to(torch::kFloat32);
}

cv::Mat reference_image() {
  return cv::imread(shared_path(kReference + "input.png").string(), cv::IMREAD_COLOR);
}

// Checks ours against the reference tensor `name` within `bound` (absolute), printing the
// largest absolute and relative (to the reference's max |value|) difference so that the margin
// shows in the log.
void expect_close(const std::string& name, const torch::Tensor& ours, double bound) {
  const torch::Tensor theirs = reference(name);
  ASSERT_EQ(ours.sizes(), theirs.sizes()) << name;
  const double worst = (ours - theirs).abs().max().item<double>();
  const double scale = theirs.abs().max().item<double>();
  std::cout << name << ": max |difference| " << worst << " (rel " << worst / scale << ", bound "
            << bound << ")\n";
  EXPECT_LE(worst, bound) << name;
}

// Both suites: two threads, as the reference was computed with, and skipped without ../shared.
class MidasTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { set_torch_threads(2); }
  void SetUp() override { MATCHLOC_REQUIRE_SHARED(kIndex); }
};

struct Traced {
  Trace trace;
  torch::Tensor depth;
};

class MidasReference : public MidasTest {
 public:
  // One forward pass of the reference input, shared by the tests.
  static const Traced& traced() {
    static const Traced run = [] {
      c10::InferenceMode inference;
      const Network network(weights_file(), torch::kCPU);
      Traced t;
      t.depth = network.forward(reference("input"), &t.trace);
      return t;
    }();
    return run;
  }
  static const Trace& trace() { return traced().trace; }

 protected:
  c10::InferenceMode inference_;
};

TEST_F(MidasReference, PreprocessingMatchesTheOriginalTransform) {
  expect_close("input", input_tensor(reference_image(), torch::kCPU), 1e-5);
}

TEST_F(MidasReference, EncoderLayersMatchTheOriginal) {
  const double bounds[4] = {2.5e-4, 8e-4, 1.5e-2, 4e-2};
  for (int level = 0; level < 4; ++level)
    expect_close("layer" + std::to_string(level + 1), trace().layer[level], bounds[level]);
}

TEST_F(MidasReference, DecoderInputsMatchTheOriginal) {
  const double bounds[4] = {2e-4, 4e-4, 5e-3, 1.5e-2};
  for (int level = 0; level < 4; ++level)
    expect_close("layer" + std::to_string(level + 1) + "_rn", trace().layer_rn[level],
                 bounds[level]);
}

TEST_F(MidasReference, RefinenetPathsMatchTheOriginal) {
  const double bounds[4] = {1.5e-3, 2e-3, 4e-3, 5e-3};
  for (int level = 3; level >= 1; --level)
    expect_close("path_" + std::to_string(level + 1), trace().path[level], bounds[level]);
  EXPECT_EQ(trace().path[0].sizes(), (c10::IntArrayRef{1, 64, 96, 128}));
  expect_close("path_1_ch0_15", trace().path[0].slice(1, 0, 16), bounds[0]);
}

TEST_F(MidasReference, HeadAndDepthMatchTheOriginal) {
  expect_close("head_prerelu", trace().head_prerelu, 1.5e-4);
  expect_close("depth", traced().depth, 1.5e-4);
}

TEST(MidasNetworkSize, ScalesTheLongerSideTo256InMultiplesOf32) {
  EXPECT_EQ(network_size({640, 480}), cv::Size(256, 192));
  EXPECT_EQ(network_size({480, 640}), cv::Size(192, 256));
  EXPECT_EQ(network_size({1241, 376}), cv::Size(256, 64));    // KITTI
  EXPECT_EQ(network_size({1920, 1080}), cv::Size(256, 128));  // 4.5 rounds to even, not to 5
  EXPECT_EQ(network_size({100, 100}), cv::Size(256, 256));    // enlarged
  EXPECT_EQ(network_size({256, 48}), cv::Size(256, 64));      // 1.5 rounds to 2
  EXPECT_EQ(network_size({256, 80}), cv::Size(256, 64));      // 2.5 rounds to 2
  matchloc::testing::expect_input_error([] { network_size({1000, 50}); }, {"midas", "1000x50"});
}

class MidasPublic : public MidasTest {
 public:
  static const MidasDepth& midas() {
    static const MidasDepth loaded(weights_file());
    return loaded;
  }
};

// The 8-bit PNG through the public estimator gives the original's depth, resized to the image
// as run.py does. The bicubic kernel's weights sum to at most 1.375 in |value| per axis, so the
// network's bound of 1.5e-4 becomes 1.5e-4 x 1.375^2 < 3e-4 after it.
TEST_F(MidasPublic, EstimateOfTheReferenceImageMatchesTheOriginal) {
  const cv::Mat image = reference_image();
  const cv::Mat depth = midas().estimate(image);
  ASSERT_EQ(depth.type(), CV_32F);
  ASSERT_EQ(depth.size(), image.size());
  c10::InferenceMode inference;
  const torch::Tensor expected = torch::upsample_bicubic2d(
      reference("depth").unsqueeze(1), {image.rows, image.cols}, /*align_corners=*/false)[0][0];
  const torch::Tensor ours =
      torch::from_blob(const_cast<uchar*>(depth.data), {depth.rows, depth.cols}, torch::kFloat32);
  const double worst = (ours - expected).abs().max().item<double>();
  std::cout << "estimate vs depth resized to 640x480: max |difference| " << worst << "\n";
  EXPECT_LE(worst, 3e-4);
  EXPECT_GT(expected.abs().max().item<double>(), 0.1);  // not a map of zeros
}

TEST_F(MidasPublic, GrayIsReplicatedAndAnySizeComesBackAtThatSize) {
  cv::Mat gray, bgr;
  cv::cvtColor(reference_image(), gray, cv::COLOR_BGR2GRAY);
  cv::cvtColor(gray, bgr, cv::COLOR_GRAY2BGR);
  EXPECT_EQ(cv::norm(midas().estimate(gray), midas().estimate(bgr), cv::NORM_INF), 0.0);

  const cv::Mat odd = reference_image()(cv::Rect(3, 5, 601, 187));  // a view with a row stride
  const cv::Mat depth = midas().estimate(odd);
  EXPECT_EQ(depth.size(), odd.size());
  EXPECT_EQ(depth.type(), CV_32F);
  EXPECT_TRUE(cv::checkRange(depth));
}

TEST_F(MidasPublic, ImagesItCannotTakeAreInputErrors) {
  using matchloc::testing::expect_input_error;
  expect_input_error([] { midas().estimate(cv::Mat()); }, {"midas", "empty"});
  const cv::Mat wide(480, 640, CV_16UC3, cv::Scalar::all(0));
  expect_input_error([&] { midas().estimate(wide); }, {"midas", "CV_16UC3"});
  const cv::Mat bgra(480, 640, CV_8UC4, cv::Scalar::all(0));
  expect_input_error([&] { midas().estimate(bgra); }, {"midas", "CV_8UC4"});
  const cv::Mat strip(20, 640, CV_8UC3, cv::Scalar::all(0));
  expect_input_error([&] { midas().estimate(strip); }, {"midas", "640x20"});
  expect_input_error([] { MidasDepth(weights_file(), "tpu"); }, {"midas", "tpu"});
  expect_input_error([] { MidasDepth(""); }, {"midas"});
}

std::string weights_bytes() {
  std::ifstream in(weights_file(), std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// A copy of the weights with `edit` applied to the JSON header (the header length rewritten).
std::string edited_weights(const std::filesystem::path& dir, const std::string& name,
                           void (*edit)(std::string& header)) {
  const std::string bytes = weights_bytes();
  uint64_t length = 0;
  std::memcpy(&length, bytes.data(), 8);
  std::string header = bytes.substr(8, length);
  edit(header);
  const uint64_t new_length = header.size();
  const std::string path = (dir / name).string();
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(&new_length), 8);
  out << header;
  out.write(bytes.data() + 8 + length, static_cast<std::streamsize>(bytes.size() - 8 - length));
  return path;
}

// Replaces every occurrence of `from"` (the tensor and its exp2 metadata entry) with `to"`.
void rename(std::string& header, const std::string& from, const std::string& to) {
  for (std::size_t at = 0; (at = header.find(from + '"', at)) != std::string::npos; at += to.size())
    header.replace(at, from.size(), to);
}

TEST_F(MidasPublic, WrongOrCorruptWeightsAreInputErrorsNamingFileAndTensor) {
  using matchloc::testing::expect_input_error;
  const auto dir = matchloc::testing::temp_dir("midas-weights");
  const auto expect_rejected = [](const std::string& path, const std::string& detail) {
    expect_input_error([&] { MidasDepth(path, "cpu"); }, {path, detail});
  };

  const std::string missing = edited_weights(dir, "missing.safetensors", [](std::string& h) {
    rename(h, "scratch.output_conv.4.bias", "scratch.output_conv.9.bias");
  });
  expect_rejected(missing, "scratch.output_conv.4.bias");

  const std::string unused = edited_weights(dir, "unused4.safetensors", [](std::string& h) {
    rename(h, "scratch.refinenet4.resConfUnit1.conv1.bias",
           "scratch.refinenet4.resConfUnit1.conv1.bia_");
  });
  expect_rejected(unused, "scratch.refinenet4.resConfUnit1.conv1.bias");

  // Two names of the same length swapped: output_conv.0.bias [32] now has shape [1].
  const std::string swapped = edited_weights(dir, "swapped.safetensors", [](std::string& h) {
    rename(h, "scratch.output_conv.0.bias", "scratch.output_conv.X.bias");
    rename(h, "scratch.output_conv.4.bias", "scratch.output_conv.0.bias");
    rename(h, "scratch.output_conv.X.bias", "scratch.output_conv.4.bias");
  });
  expect_rejected(swapped, "'scratch.output_conv.0.bias' has shape [1]");

  const std::string extra = edited_weights(dir, "extra.safetensors", [](std::string& h) {
    rename(h, "pretrained.layer1.1.num_batches_tracked", "pretrained.layer1.1.num_batches_trackeX");
  });
  expect_rejected(extra, "pretrained.layer1.1.num_batches_trackeX");

  const std::string truncated = (dir / "truncated.safetensors").string();
  const std::string bytes = weights_bytes();
  std::ofstream(truncated, std::ios::binary)
      .write(bytes.data(), static_cast<std::streamsize>(bytes.size() / 2));
  expect_rejected(truncated, "");
  expect_rejected((dir / "absent.safetensors").string(), "");
  const std::string raft =
      shared_path("models/raft-small/raft_small_random_q8.safetensors").string();
  if (std::filesystem::exists(raft)) expect_rejected(raft, "pretrained.layer1.0.weight");
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace matchloc::deep::midas
