// ALIKED against the original Python code's tensors (../shared/refvectors/aliked-*), stage by
// stage within the tolerances of their READMEs; the hand-written deformable convolution against
// plain convolution and a per-pixel reference; strict weight loading; the matcher.
#include "deep/aliked/aliked.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <opencv2/imgproc.hpp>
#include <set>

#include "core/error.h"
#include "deep/aliked/aliked_net.h"
#include "deep/keypoint_features.h"
#include "deep/runtime.h"
#include "io/image.h"
#include "support/input_error.h"
#include "support/npy.h"
#include "support/shared_data.h"

namespace matchloc::deep::aliked {
namespace {

using testing::shared_path;
using torch::indexing::Slice;

torch::Tensor npy_tensor(const std::filesystem::path& path) {
  const testing::NpyArray array = testing::read_npy(path.string());
  return torch::tensor(array.values, torch::kFloat64).view(array.shape).to(torch::kFloat32);
}

std::string weights_of(const std::string& variant) {
  return shared_path("models/aliked-" + variant + "/aliked-" + variant + ".safetensors").string();
}

float max_difference(const torch::Tensor& a, const torch::Tensor& b) {
  EXPECT_EQ(a.sizes(), b.sizes());
  if (a.sizes() != b.sizes()) return INFINITY;
  return (a - b).abs().max().item<float>();
}

// ---------------------------------------------------------------------------------------------
// Deformable convolution

// torchvision's bilinear_interpolate of deform_conv2d: zero when (y, x) lies a pixel or more
// outside the map, corners outside the map count as zero.
double sample(const torch::TensorAccessor<double, 2>& plane, double y, double x) {
  const int64_t h = plane.size(0), w = plane.size(1);
  if (y <= -1 || y >= h || x <= -1 || x >= w) return 0;
  const int64_t y0 = static_cast<int64_t>(std::floor(y)), x0 = static_cast<int64_t>(std::floor(x));
  const double fy = y - y0, fx = x - x0;
  double value = 0;
  for (int64_t dy = 0; dy < 2; ++dy)
    for (int64_t dx = 0; dx < 2; ++dx) {
      const int64_t yy = y0 + dy, xx = x0 + dx;
      if (yy < 0 || yy >= h || xx < 0 || xx >= w) continue;
      value += (dy ? fy : 1 - fy) * (dx ? fx : 1 - fx) * plane[yy][xx];
    }
  return value;
}

// The definition, one output value at a time, in double.
torch::Tensor direct_deform_conv(const torch::Tensor& x_in, const torch::Tensor& offset_in,
                                 const torch::Tensor& weight_in) {
  const torch::Tensor x = x_in.to(torch::kFloat64), offset = offset_in.to(torch::kFloat64),
                      weight = weight_in.to(torch::kFloat64);
  const int64_t batch = x.size(0), in = x.size(1), h = x.size(2), w = x.size(3),
                out = weight.size(0);
  torch::Tensor result = torch::zeros({batch, out, h, w}, torch::kFloat64);
  auto r = result.accessor<double, 4>();
  const auto xs = x.accessor<double, 4>();
  const auto offsets = offset.accessor<double, 4>();
  const auto weights = weight.accessor<double, 4>();
  for (int64_t b = 0; b < batch; ++b)
    for (int64_t o = 0; o < out; ++o)
      for (int64_t i = 0; i < h; ++i)
        for (int64_t j = 0; j < w; ++j)
          for (int64_t c = 0; c < in; ++c)
            for (int64_t k = 0; k < 9; ++k) {
              const double y = i - 1 + k / 3 + offsets[b][2 * k][i][j];
              const double xx = j - 1 + k % 3 + offsets[b][2 * k + 1][i][j];
              r[b][o][i][j] += weights[o][c][k / 3][k % 3] * sample(xs[b][c], y, xx);
            }
  return result.to(torch::kFloat32);
}

TEST(DeformConv, WithZeroOffsetsIsPlainConvolution) {
  torch::manual_seed(3);
  const torch::Tensor x = torch::randn({2, 5, 7, 9});
  const torch::Tensor weight = torch::randn({4, 5, 3, 3});
  const torch::Tensor bias = torch::randn({4});
  const torch::Tensor offset = torch::zeros({2, 18, 7, 9});
  const float difference =
      max_difference(deform_conv3x3(x, offset, weight, bias), torch::conv2d(x, weight, bias, 1, 1));
  std::printf("deform_conv3x3, zero offsets vs conv2d: max |diff| %.2g\n", difference);
  EXPECT_LT(difference, 1e-5f);
}

TEST(DeformConv, EqualsThePerPixelDefinitionForRandomOffsets) {
  torch::manual_seed(4);
  // Offsets up to 3 pixels: many taps land between pixels, beside and beyond the map's edge.
  for (const auto& [h, w] : {std::pair<int64_t, int64_t>{6, 8}, {1, 5}, {4, 1}}) {
    const torch::Tensor x = torch::randn({1, 3, h, w});
    const torch::Tensor weight = torch::randn({2, 3, 3, 3});
    const torch::Tensor offset = (torch::rand({1, 18, h, w}) - 0.5) * 6;
    const float difference =
        max_difference(deform_conv3x3(x, offset, weight), direct_deform_conv(x, offset, weight));
    std::printf("deform_conv3x3 %ldx%ld, random offsets vs the definition: max |diff| %.2g\n", h, w,
                difference);
    EXPECT_LT(difference, 1e-5f) << h << "x" << w;
  }
}

// The layout is what the test above pins down: with the x and y offsets swapped (channel 2k = x),
// the result is different.
TEST(DeformConv, SwappedOffsetChannelsGiveAnotherResult) {
  torch::manual_seed(5);
  const torch::Tensor x = torch::randn({1, 3, 6, 8});
  const torch::Tensor weight = torch::randn({2, 3, 3, 3});
  const torch::Tensor offset = (torch::rand({1, 18, 6, 8}) - 0.5) * 6;
  const torch::Tensor swapped = offset.view({1, 9, 2, 6, 8}).flip(2).reshape({1, 18, 6, 8});
  EXPECT_GT(
      max_difference(deform_conv3x3(x, swapped, weight), direct_deform_conv(x, offset, weight)),
      1e-2f);
}

// ---------------------------------------------------------------------------------------------
// The network against the original's tensors

struct Reference {
  std::filesystem::path dir;
  torch::Tensor file(const std::string& name) const { return npy_tensor(dir / name); }
};

struct Outputs {
  DenseMaps maps[2];
  Keypoints keypoints[2];
  Descriptors descriptors[2];
};

class AlikedReference : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    MATCHLOC_REQUIRE_SHARED("refvectors/aliked-" + GetParam() + "/index.json");
    MATCHLOC_REQUIRE_SHARED("models/aliked-" + GetParam());
    set_torch_threads(2);
  }
  const std::string& variant() const { return GetParam(); }
  Reference reference() const { return {shared_path("refvectors/aliked-" + variant())}; }
  static torch::Tensor input(int image) {
    return npy_tensor(shared_path("refvectors/aliked-t16/input" + std::to_string(image) + ".npy"));
  }
  const AlikedNet& net() const {
    static std::map<std::string, AlikedNet> nets;
    auto found = nets.find(variant());
    if (found == nets.end())
      found =
          nets.emplace(variant(), AlikedNet(weights_of(variant()), variant(), torch::kCPU)).first;
    return found->second;
  }
  // The original's forward on both inputs, once per variant.
  const Outputs& outputs() const {
    static std::map<std::string, Outputs> runs;
    auto found = runs.find(variant());
    if (found != runs.end()) return found->second;
    c10::InferenceMode inference;
    Outputs result;
    for (int i = 0; i < 2; ++i) {
      result.maps[i] = net().dense_maps(input(i));
      result.keypoints[i] = detect_keypoints(result.maps[i].scores, DetectionOptions{});
      result.descriptors[i] =
          net().describe(result.maps[i].features, result.keypoints[i].normalised);
    }
    return runs.emplace(variant(), result).first->second;
  }
};

// The dense feature map [1, D, rows, cols] over rows [row_begin, row_end) and columns
// [col_begin, col_end), every step-th.
torch::Tensor dense_features(const FeaturePyramid& features, int64_t row_begin, int64_t row_end,
                             int64_t col_begin, int64_t col_end, int64_t step) {
  const torch::Tensor rows = torch::arange(row_begin, row_end, step, torch::kLong);
  const torch::Tensor cols = torch::arange(col_begin, col_end, step, torch::kLong);
  const auto grid = torch::meshgrid({rows, cols}, "ij");
  const torch::Tensor values = features_at(features, grid[1].reshape(-1), grid[0].reshape(-1));
  return values.view({1, rows.size(0), cols.size(0), -1}).permute({0, 3, 1, 2});
}

TEST_P(AlikedReference, ScoreAndFeatureMaps) {
  const Reference ref = reference();
  for (int i = 0; i < 2; ++i) {
    const float score = max_difference(outputs().maps[i].scores,
                                       ref.file("score_map" + std::to_string(i) + ".npy"));
    std::printf("%s score_map%d: max |diff| %.2g (bound 2e-5)\n", variant().c_str(), i, score);
    EXPECT_LE(score, 2e-5f);
  }
  const FeaturePyramid& features = outputs().maps[0].features;
  const float strided = max_difference(dense_features(features, 0, 240, 0, 320, 8),
                                       ref.file("feature_map0_stride8.npy"));
  const float crop = max_difference(dense_features(features, 104, 136, 144, 176, 1),
                                    ref.file("feature_map0_crop.npy"));
  std::printf("%s feature map: stride-8 grid max |diff| %.2g, crop %.2g (bound 1e-5)\n",
              variant().c_str(), strided, crop);
  EXPECT_LE(strided, 1e-5f);
  EXPECT_LE(crop, 1e-5f);
}

// For each reference keypoint, the index of the port's keypoint within 0.01 px, or -1.
std::vector<int64_t> pair_keypoints(const torch::Tensor& port, const torch::Tensor& reference,
                                    float* worst_distance) {
  const torch::Tensor distance =
      torch::cdist(reference.to(torch::kFloat64), port.to(torch::kFloat64));
  std::vector<int64_t> paired(static_cast<std::size_t>(reference.size(0)), -1);
  *worst_distance = 0;
  if (port.size(0) == 0) return paired;
  const auto [nearest, index] = distance.min(1);
  for (int64_t k = 0; k < reference.size(0); ++k) {
    const double d = nearest[k].item<double>();
    if (d > 0.01) continue;
    paired[static_cast<std::size_t>(k)] = index[k].item<int64_t>();
    *worst_distance = std::max(*worst_distance, static_cast<float>(d));
  }
  return paired;
}

struct Pairing {
  std::vector<int64_t> port_of_reference;  // -1 where unpaired
  std::vector<int64_t> reference_index, port_index;
};

Pairing pairing_of(const torch::Tensor& port_pixels, const torch::Tensor& reference_pixels,
                   const std::string& what) {
  float worst = 0;
  Pairing pairing;
  pairing.port_of_reference = pair_keypoints(port_pixels, reference_pixels, &worst);
  for (std::size_t k = 0; k < pairing.port_of_reference.size(); ++k) {
    if (pairing.port_of_reference[k] < 0) continue;
    pairing.reference_index.push_back(static_cast<int64_t>(k));
    pairing.port_index.push_back(pairing.port_of_reference[k]);
  }
  const double reference_count = reference_pixels.size(0);
  std::printf("%s: %ld keypoints (reference %.0f), %zu paired within 0.01 px, worst %.2g px\n",
              what.c_str(), port_pixels.size(0), reference_count, pairing.port_index.size(), worst);
  EXPECT_LE(std::abs(port_pixels.size(0) - reference_count), 0.01 * reference_count) << what;
  EXPECT_GE(pairing.port_index.size(), 0.99 * reference_count) << what;
  // Raster order of the NMS peaks, as the original's.
  EXPECT_TRUE(std::is_sorted(pairing.port_index.begin(), pairing.port_index.end())) << what;
  EXPECT_EQ(std::set<int64_t>(pairing.port_index.begin(), pairing.port_index.end()).size(),
            pairing.port_index.size())
      << what;
  return pairing;
}

torch::Tensor rows(const torch::Tensor& t, const std::vector<int64_t>& index) {
  return t.index({torch::tensor(index, torch::kLong)});
}

TEST_P(AlikedReference, KeypointsScoresAndDescriptors) {
  const Reference ref = reference();
  for (int i = 0; i < 2; ++i) {
    const std::string n = std::to_string(i);
    const Keypoints& keypoints = outputs().keypoints[i];
    const Pairing pairing =
        pairing_of(to_pixels(keypoints.normalised, 320, 240), ref.file("keypoints" + n + ".npy"),
                   variant() + " image " + n);
    ASSERT_FALSE(pairing.port_index.empty());
    const float score =
        max_difference(rows(keypoints.scores, pairing.port_index),
                       rows(ref.file("scores" + n + ".npy"), pairing.reference_index));
    const torch::Tensor port = rows(outputs().descriptors[i].descriptors, pairing.port_index);
    const torch::Tensor expected =
        rows(ref.file("descriptors" + n + ".npy"), pairing.reference_index);
    const float descriptor = max_difference(port, expected);
    const float cosine = (port * expected).sum(1).min().item<float>();
    std::printf(
        "%s image %d: scores max |diff| %.2g (bound 1e-4), descriptors %.2g (bound 3e-5), "
        "min cosine %.7f\n",
        variant().c_str(), i, score, descriptor, cosine);
    EXPECT_LE(score, 1e-4f);
    EXPECT_LE(descriptor, 3e-5f);
    EXPECT_GE(cosine, 0.9999f);
  }
}

// The descriptor head alone, on the reference keypoints.
TEST_P(AlikedReference, SampleOffsetsAndDescriptorsOfTheReferenceKeypoints) {
  const Reference ref = reference();
  c10::InferenceMode inference;
  const Descriptors head =
      net().describe(outputs().maps[0].features, ref.file("keypoints_norm0.npy"));
  const float offsets = max_difference(head.offsets, ref.file("offsets0.npy"));
  const float descriptors = max_difference(head.descriptors, ref.file("descriptors0.npy"));
  std::printf(
      "%s SDDH on the reference keypoints: offsets max |diff| %.2g px (bound 2e-4), "
      "descriptors %.2g (bound 3e-5)\n",
      variant().c_str(), offsets, descriptors);
  EXPECT_LE(offsets, 2e-4f);
  EXPECT_LE(descriptors, 3e-5f);
}

double jaccard(const std::set<std::pair<int64_t, int64_t>>& a,
               const std::set<std::pair<int64_t, int64_t>>& b) {
  std::size_t common = 0;
  for (const auto& pair : a) common += b.count(pair);
  const std::size_t all = a.size() + b.size() - common;
  return all == 0 ? 1.0 : static_cast<double>(common) / all;
}

TEST_P(AlikedReference, MutualNearestNeighbourMatches) {
  const Reference ref = reference();
  // Port keypoint index -> reference keypoint index, so that matches compare as reference pairs.
  std::map<int64_t, int64_t> to_reference[2];
  for (int i = 0; i < 2; ++i) {
    const Pairing pairing = pairing_of(to_pixels(outputs().keypoints[i].normalised, 320, 240),
                                       ref.file("keypoints" + std::to_string(i) + ".npy"),
                                       variant() + " image " + std::to_string(i));
    for (std::size_t k = 0; k < pairing.port_index.size(); ++k)
      to_reference[i][pairing.port_index[k]] = pairing.reference_index[k];
  }
  const auto as_reference = [&](const std::vector<std::pair<int64_t, int64_t>>& pairs) {
    std::set<std::pair<int64_t, int64_t>> mapped;
    for (const auto& [a, b] : pairs) {
      const auto ra = to_reference[0].find(a), rb = to_reference[1].find(b);
      mapped.emplace(ra == to_reference[0].end() ? -1 - a : ra->second,
                     rb == to_reference[1].end() ? -1 - b : rb->second);
    }
    return mapped;
  };
  const auto reference_pairs = [&](const std::string& file) {
    const torch::Tensor m = ref.file(file).to(torch::kLong);
    std::set<std::pair<int64_t, int64_t>> pairs;
    for (int64_t k = 0; k < m.size(0); ++k)
      pairs.emplace(m[k][0].item<int64_t>(), m[k][1].item<int64_t>());
    return pairs;
  };
  c10::InferenceMode inference;
  for (const auto& [file, threshold] :
       {std::pair<std::string, float>{"matches_mnn.npy", -1.f}, {"matches_mnn075.npy", 0.75f}}) {
    const auto port = as_reference(mutual_nearest_indices(
        outputs().descriptors[0].descriptors, outputs().descriptors[1].descriptors, threshold));
    const auto expected = reference_pairs(file);
    const double overlap = jaccard(port, expected);
    std::printf("%s %s: %zu matches (reference %zu), Jaccard %.4f (bound 0.98)\n",
                variant().c_str(), file.c_str(), port.size(), expected.size(), overlap);
    EXPECT_GE(overlap, 0.98) << file;
  }
}

// The gray path (summed first-layer kernels) is the RGB path with three equal channels.
TEST_P(AlikedReference, GrayInputIsRgbWithEqualChannels) {
  c10::InferenceMode inference;
  const torch::Tensor gray = input(0).mean(1, true);
  const float difference = max_difference(net().dense_maps(gray).scores,
                                          net().dense_maps(gray.expand({1, 3, 240, 320})).scores);
  EXPECT_LT(difference, 1e-5f);
}

// The feature map at pixels is the original's dense map (levels upsampled, concatenated,
// normalised, cropped) also where the padding puts the image off the padded frame's corner.
TEST_P(AlikedReference, FeaturesAtPixelsAreTheDenseMapOfAPaddedImage) {
  c10::InferenceMode inference;
  const int64_t height = 70, width = 90;  // padded to 96 x 96: top 13, left 3
  const torch::Tensor image =
      input(1).index({Slice(), Slice(), Slice(20, 20 + height), Slice(30, 30 + width)});
  const FeaturePyramid features = net().dense_maps(image).features;
  ASSERT_EQ(features.top, 13);
  ASSERT_EQ(features.left, 3);
  std::vector<torch::Tensor> levels;
  for (const torch::Tensor& level : features.levels)
    levels.push_back(
        torch::upsample_bilinear2d(level.permute({2, 0, 1}).unsqueeze(0), {96, 96}, true));
  const torch::Tensor dense =
      torch::nn::functional::normalize(torch::cat(levels, 1),
                                       torch::nn::functional::NormalizeFuncOptions().dim(1))
          .index({Slice(), Slice(), Slice(13, 13 + height), Slice(3, 3 + width)});
  EXPECT_LT(max_difference(dense_features(features, 0, height, 0, width, 1), dense), 1e-6f);
}

INSTANTIATE_TEST_SUITE_P(Variants, AlikedReference, ::testing::Values("t16", "n16"),
                         [](const auto& info) { return info.param; });

// ---------------------------------------------------------------------------------------------
// Weights

TEST(AlikedWeights, AnotherVariantsFileIsRejectedNamingIt) {
  MATCHLOC_REQUIRE_SHARED("models/aliked-t16");
  const std::string t16 = weights_of("t16");
  testing::expect_input_error([&] { AlikedNet(t16, "n16", torch::kCPU); }, {t16});
  testing::expect_input_error([&] { AlikedNet(weights_of("n16"), "t16", torch::kCPU); },
                              {weights_of("n16")});
}

TEST(AlikedWeights, ATruncatedFileIsRejectedNamingIt) {
  MATCHLOC_REQUIRE_SHARED("models/aliked-t16");
  const std::string copy =
      (testing::temp_dir("aliked-truncated") / "aliked-t16.safetensors").string();
  {
    std::ifstream in(weights_of("t16"), std::ios::binary);
    const std::string bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    std::ofstream(copy, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  }
  testing::expect_input_error([&] { AlikedNet(copy, "t16", torch::kCPU); }, {copy});
}

TEST(AlikedWeights, UnknownVariantIsAnInputError) {
  EXPECT_THROW(AlikedNet(weights_of("t16"), "n32", torch::kCPU), InputError);
}

// ---------------------------------------------------------------------------------------------
// The matcher

// One of the two 640x480 TUM frames, at full size or (quicker tests) halved.
cv::Mat tum_frame(int image, bool halved = true) {
  const char* names[2] = {"frame0_1311868169.163498.png", "frame1_1311868169.263274.png"};
  const cv::Mat gray =
      io::load_gray(shared_path(std::string("refvectors/xfeat/") + names[image]).string());
  if (!halved) return gray;
  cv::Mat half;
  cv::resize(gray, half, {}, 0.5, 0.5, cv::INTER_AREA);
  return half;
}

AlikedOptions options_of(const std::string& variant) {
  AlikedOptions options;
  options.variant = variant;
  options.weights = weights_of(variant);
  return options;
}

TEST(AlikedMatcher, MatchesAFrameWithItselfOneToOne) {
  MATCHLOC_REQUIRE_SHARED("models/aliked-t16");
  set_torch_threads(2);
  const auto matcher = make_aliked_matcher(options_of("t16"));
  EXPECT_EQ(matcher->name(), "aliked-t16");
  const cv::Mat gray = tum_frame(0);
  const auto features = matcher->prepare(gray, {});
  const auto locations = features->locations();
  ASSERT_GT(locations.size(), 200u);
  for (const cv::Point2f& p : locations) {
    ASSERT_GE(p.x, 0.f);
    ASSERT_LE(p.x, gray.cols - 1.f);
    ASSERT_GE(p.y, 0.f);
    ASSERT_LE(p.y, gray.rows - 1.f);
  }
  const auto matches = matcher->match(*features, *features);
  EXPECT_EQ(matches.size(), locations.size());
  for (const Match& m : matches) {
    EXPECT_EQ(m.a, m.b);
    EXPECT_NEAR(m.confidence, 1.f, 1e-5f);
  }
}

TEST(AlikedMatcher, KeepsOnlyKeypointsTheMaskAllows) {
  MATCHLOC_REQUIRE_SHARED("models/aliked-t16");
  set_torch_threads(2);
  const auto matcher = make_aliked_matcher(options_of("t16"));
  const cv::Mat gray = tum_frame(1);
  cv::Mat mask(gray.size(), CV_8UC1, cv::Scalar(255));
  mask.colRange(0, gray.cols / 2).setTo(0);
  const auto everywhere = matcher->prepare(gray, {})->locations();
  const auto masked = matcher->prepare(gray, mask)->locations();
  const auto on_the_left = [&](const cv::Point2f& p) { return std::lround(p.x) < gray.cols / 2; };
  ASSERT_GT(std::count_if(everywhere.begin(), everywhere.end(), on_the_left), 50);
  ASSERT_GT(masked.size(), 50u);
  EXPECT_EQ(std::count_if(masked.begin(), masked.end(), on_the_left), 0);
  // Away from the mask's edge the keypoints are those of the unmasked image.
  const auto far_right = [&](const cv::Point2f& p) { return p.x > gray.cols / 2 + 4; };
  EXPECT_EQ(std::count_if(masked.begin(), masked.end(), far_right),
            std::count_if(everywhere.begin(), everywhere.end(), far_right));
}

TEST(AlikedMatcher, RejectsBadInputAndOptions) {
  MATCHLOC_REQUIRE_SHARED("models/aliked-t16");
  const auto matcher = make_aliked_matcher(options_of("t16"));
  EXPECT_THROW(matcher->prepare(cv::Mat(48, 64, CV_8UC3, cv::Scalar(0)), {}),
               std::invalid_argument);
  struct Other final : FrameFeatures {
    std::vector<cv::Point2f> locations() const override { return {}; }
  };
  const auto features = matcher->prepare(cv::Mat(48, 64, CV_8UC1, cv::Scalar(7)), {});
  EXPECT_THROW(matcher->match(Other{}, *features), std::invalid_argument);
  for (const auto& change : std::vector<std::function<void(AlikedOptions&)>>{
           [](AlikedOptions& o) { o.weights.clear(); }, [](AlikedOptions& o) { o.variant = "n32"; },
           [](AlikedOptions& o) { o.device = "tpu"; },
           [](AlikedOptions& o) { o.score_threshold = 0.f; },
           [](AlikedOptions& o) { o.max_keypoints = 0; }, [](AlikedOptions& o) { o.top_k = 0; },
           [](AlikedOptions& o) { o.min_similarity = 2.f; }}) {
    AlikedOptions options = options_of("t16");
    change(options);
    EXPECT_THROW(make_aliked_matcher(options), InputError);
  }
}

TEST(AlikedMatcher, TopKModeKeepsThatManyKeypoints) {
  MATCHLOC_REQUIRE_SHARED("models/aliked-t16");
  AlikedOptions options = options_of("t16");
  options.top_k = 100;
  EXPECT_EQ(make_aliked_matcher(options)->prepare(tum_frame(0), {})->locations().size(), 100u);
}

}  // namespace
}  // namespace matchloc::deep::aliked
