// The pieces every learned model shares: strict weight loading, BatchNorm folding, image
// tensors and mutual nearest-neighbour matching.
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "core/error.h"
#include "deep/keypoint_features.h"
#include "deep/layers.h"
#include "deep/runtime.h"
#include "deep/tensor_image.h"
#include "deep/weights.h"
#include "support/input_error.h"
#include "support/shared_data.h"

namespace matchloc::deep {
namespace {

// A safetensors file of float32 tensors, written with the format's own layout.
std::string write_weights(const std::string& name,
                          const std::map<std::string, torch::Tensor>& tensors) {
  nlohmann::json header = nlohmann::json::object();
  std::string data;
  for (const auto& [key, tensor] : tensors) {
    const torch::Tensor t = tensor.to(torch::kFloat32).contiguous();
    const std::size_t begin = data.size();
    data.append(reinterpret_cast<const char*>(t.data_ptr<float>()), t.numel() * sizeof(float));
    header[key] = {
        {"dtype", "F32"}, {"shape", t.sizes().vec()}, {"data_offsets", {begin, data.size()}}};
  }
  const std::string text = header.dump();
  const uint64_t length = text.size();
  const auto path = (testing::temp_dir("deep-" + name) / "w.safetensors").string();
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(&length), 8);
  out << text << data;
  return path;
}

TEST(Weights, TakesCheckedTensorsAndRejectsMismatches) {
  torch::manual_seed(1);
  const torch::Tensor w = torch::randn({4, 3});
  const auto path = write_weights("take", {{"fc.weight", w}, {"fc.bias", torch::randn({4})}});
  Weights weights(path);
  EXPECT_TRUE(torch::equal(weights.take("fc.weight", {4, 3}), w));
  EXPECT_THROW(weights.take("fc.weight", {3, 4}), InputError);
  EXPECT_THROW(weights.take("conv.weight", {4, 3}), InputError);
  testing::expect_input_error([&] { weights.expect_all_taken(); }, {"fc.bias", path});
  weights.skip("fc.bias");
  EXPECT_NO_THROW(weights.expect_all_taken());
}

TEST(Layers, FoldedBatchNormEqualsConvolutionThenBatchNorm) {
  torch::manual_seed(2);
  const torch::Tensor x = torch::randn({1, 3, 9, 11});
  const std::map<std::string, torch::Tensor> tensors = {
      {"conv.weight", torch::randn({5, 3, 3, 3})},  {"conv.bias", torch::randn({5})},
      {"bn.weight", torch::rand({5}) + 0.5},        {"bn.bias", torch::randn({5})},
      {"bn.running_mean", torch::randn({5}) * 0.3}, {"bn.running_var", torch::rand({5}) + 0.5}};
  Weights weights(write_weights("fold", tensors));
  const Conv2d conv = load_conv(weights, "conv", {3, 5, 3, 2, 1, true});
  const torch::Tensor expected = torch::batch_norm(
      torch::conv2d(x, tensors.at("conv.weight"), tensors.at("conv.bias"), 2, 1),
      tensors.at("bn.weight"), tensors.at("bn.bias"), tensors.at("bn.running_mean"),
      tensors.at("bn.running_var"), false, 0.1, 1e-5, false);
  const torch::Tensor folded = fold_batch_norm(conv, weights, "bn", 1e-5)(x);
  EXPECT_EQ(folded.sizes(), expected.sizes());
  EXPECT_LT((folded - expected).abs().max().item<float>(), 1e-5f);
  EXPECT_NO_THROW(weights.expect_all_taken());
  // A wrong epsilon shows: the check above can fail.
  Weights again(write_weights("fold-eps", tensors));
  const torch::Tensor wrong =
      fold_batch_norm(load_conv(again, "conv", {3, 5, 3, 2, 1, true}), again, "bn", 1e-1)(x);
  EXPECT_GT((wrong - expected).abs().max().item<float>(), 1e-3f);
}

TEST(TensorImage, ConvertsRegionsOfInterestWithTheirStride) {
  cv::Mat image(6, 8, CV_8UC1);
  for (int y = 0; y < image.rows; ++y)
    for (int x = 0; x < image.cols; ++x) image.at<uint8_t>(y, x) = static_cast<uint8_t>(10 * y + x);
  const cv::Mat roi = image(cv::Rect(2, 1, 5, 4));  // not continuous
  const torch::Tensor t = gray_to_tensor(roi);
  ASSERT_EQ(t.sizes(), (std::vector<int64_t>{1, 1, 4, 5}));
  for (int y = 0; y < roi.rows; ++y)
    for (int x = 0; x < roi.cols; ++x)
      EXPECT_FLOAT_EQ(t[0][0][y][x].item<float>(), roi.at<uint8_t>(y, x) / 255.f);
  cv::Mat mask = cv::Mat::zeros(4, 5, CV_8UC1);
  mask.at<uint8_t>(2, 3) = 255;
  EXPECT_EQ(mask_to_tensor(mask).sum().item<int64_t>(), 1);
  EXPECT_TRUE(mask_to_tensor(mask)[2][3].item<bool>());
  EXPECT_FALSE(mask_to_tensor(cv::Mat()).defined());
}

TEST(MutualNearest, EqualsBruteForce) {
  torch::manual_seed(3);
  const torch::Tensor a = torch::nn::functional::normalize(
      torch::randn({300, 16}), torch::nn::functional::NormalizeFuncOptions().dim(1));
  const torch::Tensor b = torch::nn::functional::normalize(
      torch::randn({250, 16}), torch::nn::functional::NormalizeFuncOptions().dim(1));
  const torch::Tensor s = torch::mm(a, b.t());
  using Pairs = std::set<std::pair<int64_t, int64_t>>;
  Pairs expected;
  for (int64_t i = 0; i < a.size(0); ++i) {
    const int64_t j = s[i].argmax().item<int64_t>();
    if (s.select(1, j).argmax().item<int64_t>() == i && s[i][j].item<float>() >= 0.3f)
      expected.insert({i, j});
  }
  const auto found = mutual_nearest_indices(a, b, 0.3f);
  EXPECT_EQ(Pairs(found.begin(), found.end()), expected);
  EXPECT_GT(expected.size(), 10u);
  EXPECT_TRUE(mutual_nearest_indices(a, b.slice(0, 0, 0), -1.f).empty());
}

TEST(Runtime, ChecksTheDevice) {
  EXPECT_NO_THROW(check_device("cpu", "--device"));
  EXPECT_THROW(check_device("tpu", "--device"), InputError);
  set_torch_threads(2);
  EXPECT_EQ(torch::get_num_threads(), 2);
}

}  // namespace
}  // namespace matchloc::deep
