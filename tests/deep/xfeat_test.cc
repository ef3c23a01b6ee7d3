// XFeat against the original Python code's tensors (../shared/refvectors/xfeat, tolerances from
// its README), on both backbones (LibTorch and cv::dnn), and the matchers' public behaviour.
#include "deep/xfeat/xfeat.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <set>

#include "core/error.h"
#include "deep/keypoint_features.h"
#include "deep/runtime.h"
#include "deep/xfeat/backbone.h"
#include "deep/xfeat/detection.h"
#include "support/input_error.h"
#include "support/npy.h"
#include "support/shared_data.h"

namespace matchloc::deep::xfeat {
namespace {

using matchloc::testing::read_npy;
using matchloc::testing::shared_path;

std::string reference_file(const std::string& name) {
  return shared_path("refvectors/xfeat/" + name).string();
}
std::string model_file(const std::string& name) {
  return shared_path("models/xfeat/" + name).string();
}

torch::Tensor reference(const std::string& name) {
  const auto array = read_npy(reference_file(name));
  return torch::tensor(array.values, torch::kFloat64).view(array.shape).to(torch::kFloat32);
}

double max_abs_difference(const torch::Tensor& a, const torch::Tensor& b) {
  if (a.sizes() != b.sizes()) return 1e300;
  return (a - b).abs().max().item<double>();
}

const Backbone& backbone(const std::string& kind) {
  if (kind == "onnx") {
    static const OnnxBackbone onnx(model_file("xfeat.onnx"));
    return onnx;
  }
  static const TorchBackbone libtorch(model_file("xfeat.safetensors"), torch::kCPU);
  return libtorch;
}

RawOutputs run(const std::string& kind, int image) {
  c10::InferenceMode inference;
  return backbone(kind).forward(reference("input" + std::to_string(image) + ".npy"));
}

// The reference tensors at top_k = 2048 (the README's setting).
Detections detect(const std::string& kind, int image) {
  c10::InferenceMode inference;
  return detect_and_compute(run(kind, image), {2048, 0.05});
}

using Pixel = std::pair<int, int>;

// Keypoint (x, y) -> its row.
std::map<Pixel, int64_t> rows_by_pixel(const torch::Tensor& keypoints) {
  std::map<Pixel, int64_t> rows;
  const torch::Tensor xy = keypoints.round().to(torch::kInt32).contiguous();
  for (int64_t i = 0; i < xy.size(0); ++i) rows[{xy[i][0].item<int>(), xy[i][1].item<int>()}] = i;
  return rows;
}

std::set<std::pair<Pixel, Pixel>> matched_pixels(
    const torch::Tensor& keypoints0, const torch::Tensor& keypoints1,
    const std::vector<std::pair<int64_t, int64_t>>& pairs) {
  const torch::Tensor xy0 = keypoints0.round().to(torch::kInt32);
  const torch::Tensor xy1 = keypoints1.round().to(torch::kInt32);
  std::set<std::pair<Pixel, Pixel>> pixels;
  for (const auto& [i, j] : pairs)
    pixels.insert({{xy0[i][0].item<int>(), xy0[i][1].item<int>()},
                   {xy1[j][0].item<int>(), xy1[j][1].item<int>()}});
  return pixels;
}

template <typename Set>
double jaccard(const Set& a, const Set& b) {
  std::size_t common = 0;
  for (const auto& item : a) common += b.count(item);
  return static_cast<double>(common) / static_cast<double>(a.size() + b.size() - common);
}

// Every test needs the reference tensors and both model files.
class XFeatData : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { set_torch_threads(2); }
  void SetUp() override {
    MATCHLOC_REQUIRE_SHARED("refvectors/xfeat/index.json");
    MATCHLOC_REQUIRE_SHARED("models/xfeat/xfeat.safetensors");
    MATCHLOC_REQUIRE_SHARED("models/xfeat/xfeat.onnx");
  }
};

// Parameter: the backbone, "libtorch" or "onnx".
class XFeat : public XFeatData, public ::testing::WithParamInterface<std::string> {};

TEST_P(XFeat, RawOutputsMatchTheOriginal) {
  const RawOutputs out0 = run(GetParam(), 0);
  const double feats = max_abs_difference(out0.feats, reference("feats0.npy"));
  const double logits = max_abs_difference(out0.keypoint_logits, reference("keypoint_logits0.npy"));
  const double heatmap0 = max_abs_difference(out0.heatmap, reference("heatmap0.npy"));
  const double heatmap1 = max_abs_difference(run(GetParam(), 1).heatmap, reference("heatmap1.npy"));
  std::cout << GetParam() << ": max abs diff feats " << feats << ", keypoint logits " << logits
            << ", heatmap " << heatmap0 << " / " << heatmap1 << "\n";
  EXPECT_LE(feats, 2e-4);
  EXPECT_LE(logits, 3e-4);
  EXPECT_LE(heatmap0, 1.5e-5);
  EXPECT_LE(heatmap1, 1.5e-5);
}

TEST_P(XFeat, KeypointsScoresAndDescriptorsMatchTheOriginal) {
  for (int image : {0, 1}) {
    const Detections found = detect(GetParam(), image);
    const std::string suffix = std::to_string(image) + ".npy";
    const torch::Tensor keypoints = reference("keypoints" + suffix);
    const torch::Tensor scores = reference("scores" + suffix);
    const torch::Tensor descriptors = reference("descriptors" + suffix);
    ASSERT_EQ(found.keypoints.size(0), keypoints.size(0));
    ASSERT_EQ(found.descriptors.size(1), 64);

    const auto ours = rows_by_pixel(found.keypoints);
    std::vector<int64_t> their_rows, our_rows;
    for (const auto& [pixel, row] : rows_by_pixel(keypoints)) {
      const auto it = ours.find(pixel);
      if (it == ours.end()) continue;
      their_rows.push_back(row);
      our_rows.push_back(it->second);
    }
    const auto rows = [](const std::vector<int64_t>& r) { return torch::tensor(r, torch::kInt64); };
    const double shared = static_cast<double>(their_rows.size()) / keypoints.size(0);
    const double score = max_abs_difference(found.scores.index_select(0, rows(our_rows)),
                                            scores.index_select(0, rows(their_rows)));
    const double descriptor = max_abs_difference(found.descriptors.index_select(0, rows(our_rows)),
                                                 descriptors.index_select(0, rows(their_rows)));
    std::cout << GetParam() << " image " << image << ": " << found.keypoints.size(0)
              << " keypoints, " << 100 * shared << "% at the same pixels; max abs diff scores "
              << score << ", descriptors " << descriptor << "\n";
    EXPECT_GE(shared, 0.99);
    EXPECT_LE(score, 2e-5);
    EXPECT_LE(descriptor, 1e-5);
  }
}

TEST_P(XFeat, MutualNearestMatchesAreTheOriginals) {
  const Detections found0 = detect(GetParam(), 0), found1 = detect(GetParam(), 1);
  const auto ours =
      matched_pixels(found0.keypoints, found1.keypoints,
                     mutual_nearest_indices(found0.descriptors, found1.descriptors, -1.f));

  const auto original = read_npy(reference_file("matches_mnn.npy"));
  std::vector<std::pair<int64_t, int64_t>> pairs;
  for (int64_t k = 0; k < original.shape[0]; ++k)
    pairs.emplace_back(static_cast<int64_t>(original.values[2 * k]),
                       static_cast<int64_t>(original.values[2 * k + 1]));
  const auto theirs =
      matched_pixels(reference("keypoints0.npy"), reference("keypoints1.npy"), pairs);
  const double overlap = jaccard(ours, theirs);
  std::cout << GetParam() << ": " << ours.size() << " matches (original " << theirs.size()
            << "), Jaccard " << overlap << "\n";
  EXPECT_GE(overlap, 0.98);
}

INSTANTIATE_TEST_SUITE_P(Backbones, XFeat, ::testing::Values("libtorch", "onnx"));

// The public matchers on the reference frames, as a pipeline calls them (8-bit gray).
class XFeatMatcher : public XFeatData {
 protected:
  static cv::Mat frame(int image) {
    const std::string name =
        image == 0 ? "frame0_1311868169.163498.png" : "frame1_1311868169.263274.png";
    return cv::imread(reference_file(name), cv::IMREAD_GRAYSCALE);
  }

  static XFeatOptions options(const std::string& weights, int top_k = 4096) {
    XFeatOptions o;
    o.weights = model_file(weights);
    o.top_k = top_k;
    return o;
  }
};

const LearnedKeypoints& keypoints_of(const std::shared_ptr<const FrameFeatures>& features) {
  return dynamic_cast<const LearnedKeypoints&>(*features);
}

std::set<std::pair<Pixel, Pixel>> match_pixels(const std::vector<Match>& matches) {
  std::set<std::pair<Pixel, Pixel>> pixels;
  for (const Match& m : matches)
    pixels.insert({{cvRound(m.a.x), cvRound(m.a.y)}, {cvRound(m.b.x), cvRound(m.b.y)}});
  return pixels;
}

TEST_F(XFeatMatcher, BothBackendsGiveTheSameMatches) {
  const auto libtorch = make_xfeat_matcher(options("xfeat.safetensors"));
  const auto onnx = make_xfeat_onnx_matcher(options("xfeat.onnx"));
  const cv::Mat image0 = frame(0), image1 = frame(1);
  const auto a0 = libtorch->prepare(image0, {}), a1 = libtorch->prepare(image1, {});
  const auto b0 = onnx->prepare(image0, {}), b1 = onnx->prepare(image1, {});
  EXPECT_EQ(keypoints_of(a0).keypoints.size(), 4096u);  // over 5000 candidates in these frames
  const auto matches = libtorch->match(*a0, *a1);
  const double overlap = jaccard(match_pixels(matches), match_pixels(onnx->match(*b0, *b1)));
  std::cout << matches.size() << " matches, Jaccard of the two backends " << overlap << "\n";
  EXPECT_GT(matches.size(), 1000u);
  EXPECT_GE(overlap, 0.98);
}

TEST_F(XFeatMatcher, MaskedPixelsGetNoKeypointsAndFreeTheirPlaces) {
  const auto matcher = make_xfeat_matcher(options("xfeat.safetensors", 2048));
  const cv::Mat image = frame(0);
  cv::Mat mask(image.size(), CV_8U, cv::Scalar(255));
  mask.colRange(0, image.cols / 2).setTo(0);
  const auto features = matcher->prepare(image, mask);
  const LearnedKeypoints& found = keypoints_of(features);
  EXPECT_EQ(found.keypoints.size(), 2048u);  // the right half alone has over 2048 candidates
  EXPECT_EQ(found.descriptors.size(0), 2048);
  for (const cv::Point2f& p : found.keypoints) ASSERT_GE(p.x, image.cols / 2);
}

TEST_F(XFeatMatcher, OtherSizesAreResizedToMultiplesOf32AndScaledBack) {
  const auto matcher = make_xfeat_matcher(options("xfeat.safetensors"));
  cv::Mat image;
  cv::copyMakeBorder(frame(0), image, 0, 10, 0, 20, cv::BORDER_REFLECT);  // 660x490 -> 640x480
  const auto features = matcher->prepare(image, {});
  const LearnedKeypoints& found = keypoints_of(features);
  ASSERT_GT(found.keypoints.size(), 1000u);
  for (const cv::Point2f& p : found.keypoints) {
    const float x = p.x * 640 / 660, y = p.y * 480 / 490;  // back on the network's grid
    ASSERT_NEAR(x, std::round(x), 1e-3);
    ASSERT_NEAR(y, std::round(y), 1e-3);
    ASSERT_LT(p.x, 660);
    ASSERT_LT(p.y, 490);
  }
}

TEST_F(XFeatMatcher, OnnxRefusesOtherSizes) {
  const auto onnx = make_xfeat_onnx_matcher(options("xfeat.onnx"));
  const cv::Mat kitti_size(370, 1226, CV_8U, cv::Scalar(0));
  testing::expect_input_error([&] { onnx->prepare(kitti_size, {}); }, {"fixed at 640x480"});
  testing::expect_input_error([&] { onnx->prepare(kitti_size, {}); }, {"use the matcher 'xfeat'"});
}

TEST_F(XFeatMatcher, WrongOrTruncatedWeightsAreInputErrors) {
  MATCHLOC_REQUIRE_SHARED("models/aliked-t16/aliked-t16.safetensors");
  const std::string other = shared_path("models/aliked-t16/aliked-t16.safetensors").string();
  XFeatOptions o = options("xfeat.safetensors");
  o.weights = other;
  testing::expect_input_error([&] { make_xfeat_matcher(o); }, {other});

  const auto dir = matchloc::testing::temp_dir("xfeat-weights");
  const std::string truncated = (dir / "xfeat.safetensors").string();
  {
    std::ifstream in(model_file("xfeat.safetensors"), std::ios::binary);
    std::vector<char> bytes(std::istreambuf_iterator<char>(in), {});
    std::ofstream(truncated, std::ios::binary).write(bytes.data(), bytes.size() / 2);
  }
  o.weights = truncated;
  testing::expect_input_error([&] { make_xfeat_matcher(o); }, {truncated});
  std::filesystem::remove_all(dir);
}

TEST_F(XFeatMatcher, AFileThatIsNotOnnxIsAnInputError) {
  const std::string not_onnx = model_file("xfeat.safetensors");
  testing::expect_input_error([&] { make_xfeat_onnx_matcher(options("xfeat.safetensors")); },
                              {not_onnx});
  const std::string missing = model_file("missing.onnx");
  testing::expect_input_error([&] { make_xfeat_onnx_matcher(options("missing.onnx")); }, {missing});
}

}  // namespace
}  // namespace matchloc::deep::xfeat
