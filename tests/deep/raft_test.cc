// RAFT-small against the original Python code's tensors (../shared/refvectors/raft-small, on its
// seeded random weights; bounds from its README), and the public flow estimator and matcher.
#include "deep/raft/raft.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "deep/raft/raft_model.h"
#include "deep/runtime.h"
#include "support/input_error.h"
#include "support/npy.h"
#include "support/shared_data.h"

namespace matchloc::deep::raft {
namespace {

using matchloc::testing::read_npy;
using matchloc::testing::shared_path;

const char* const kIndex = "refvectors/raft-small/index.json";

std::string weights_file() {
  return shared_path("models/raft-small/raft_small_random_q8.safetensors").string();
}

torch::Tensor reference(const std::string& name) {
  const auto array = read_npy(shared_path("refvectors/raft-small/" + name).string());
  return torch::tensor(array.values, torch::kFloat64).view(array.shape).to(torch::kFloat32);
}

cv::Mat reference_image(int index) {
  return cv::imread(
      shared_path("refvectors/raft-small/input" + std::to_string(index) + ".png").string(),
      cv::IMREAD_COLOR);
}

// The largest absolute difference, printed so that the margin to the bound shows in the log.
double difference(const std::string& what, const torch::Tensor& ours, const torch::Tensor& theirs) {
  EXPECT_EQ(ours.sizes(), theirs.sizes()) << what;
  if (ours.sizes() != theirs.sizes()) return 1e300;
  const double worst = (ours - theirs).abs().max().item<double>();
  std::cout << what << ": max |difference| " << worst << "\n";
  return worst;
}

class RaftReference : public ::testing::Test {
 public:
  static const Network& network() {
    static const Network loaded(weights_file(), torch::kCPU);
    return loaded;
  }

 protected:
  static void SetUpTestSuite() { set_torch_threads(2); }
  void SetUp() override { MATCHLOC_REQUIRE_SHARED(kIndex); }

  c10::InferenceMode inference_;
};

TEST_F(RaftReference, EncodersMatchTheOriginal) {
  const torch::Tensor image1 = reference("image1.npy"), image2 = reference("image2.npy");
  EXPECT_LE(difference("fmap1", network().features(image1), reference("fmap1.npy")), 3e-4);
  EXPECT_LE(difference("fmap2", network().features(image2), reference("fmap2.npy")), 3e-4);
  EXPECT_LE(difference("cnet", network().context(image1), reference("cnet.npy")), 5e-5);
}

CorrelationFeatures correlation_features(int image) {
  return CorrelationPyramid::features(
      RaftReference::network().features(reference("image" + std::to_string(image) + ".npy")));
}

TEST_F(RaftReference, CorrelationLookupAtZeroFlowMatchesTheOriginal) {
  const CorrelationPyramid correlation(correlation_features(1), correlation_features(2));
  const torch::Tensor coords0 = coordinate_grid(24, 32, torch::kCPU);
  EXPECT_LE(difference("corr_lookup_it1 (CPU lookup)", correlation.lookup(coords0),
                       reference("corr_lookup_it1.npy")),
            5e-3);
  EXPECT_LE(difference("corr_lookup_it1 (grid_sample)", correlation.lookup_by_grid_sample(coords0),
                       reference("corr_lookup_it1.npy")),
            5e-3);
}

// The CPU lookup equals the original's grid_sample at fractional positions that reach beyond
// the map (zero padding), in both directions.
TEST_F(RaftReference, CpuLookupEqualsGridSampleOnTheVolume) {
  const torch::Tensor coords =
      coordinate_grid(24, 32, torch::kCPU) + 4 * reference("flow_low_it12.npy");
  for (const bool backward : {false, true}) {
    const CorrelationPyramid correlation(correlation_features(backward ? 2 : 1),
                                         correlation_features(backward ? 1 : 2));
    const torch::Tensor expected = correlation.lookup_by_grid_sample(coords);
    EXPECT_LE(difference(backward ? "b->a" : "a->b", correlation.lookup(coords), expected), 5e-3);
    EXPECT_GT((expected == 0).sum().item<int64_t>(), 0);  // some samples are padding
  }
}

TEST_F(RaftReference, EveryIterationAndTheUpsampledFlowMatchTheOriginal) {
  const Encoding a = network().encode(reference("image1.npy"), /*with_context=*/true);
  const Encoding b = network().encode(reference("image2.npy"), /*with_context=*/false);
  std::vector<torch::Tensor> each;
  const torch::Tensor flow =
      network().flow(a, CorrelationPyramid(a.correlation, b.correlation), 12, &each);
  ASSERT_EQ(each.size(), 12u);

  const torch::Tensor iterations = reference("flow_low_iters.npy");
  for (int64_t i = 0; i < 12; ++i)
    EXPECT_LE(difference("flow_low iteration " + std::to_string(i + 1), each[i][0], iterations[i]),
              1e-4);
  EXPECT_LE(difference("flow_low_it1", each[0], reference("flow_low_it1.npy")), 1e-4);
  EXPECT_LE(difference("flow_low_it12", flow, reference("flow_low_it12.npy")), 1e-4);
  EXPECT_LE(difference("flow_up_it1", upflow8(each[0]), reference("flow_up_it1.npy")), 1e-3);
  EXPECT_LE(difference("flow_up_it12", upflow8(flow), reference("flow_up_it12.npy")), 1e-3);
}

TEST(RaftPadding, SplitsAsInputPadder) {
  const Padding kitti({1226, 370});
  EXPECT_EQ(kitti.left, 3);
  EXPECT_EQ(kitti.right, 3);
  EXPECT_EQ(kitti.top, 3);
  EXPECT_EQ(kitti.bottom, 3);
  EXPECT_EQ(kitti.padded({1226, 370}), cv::Size(1232, 376));
  const Padding odd({251, 256});
  EXPECT_EQ(odd.left, 2);
  EXPECT_EQ(odd.right, 3);
  EXPECT_EQ(odd.top, 0);
  EXPECT_EQ(odd.bottom, 0);
}

RaftOptions options() {
  RaftOptions raft;
  raft.weights = weights_file();
  return raft;
}

cv::Mat to_mat(const torch::Tensor& chw) {
  const torch::Tensor hwc = chw.permute({1, 2, 0}).contiguous();
  return cv::Mat(static_cast<int>(hwc.size(0)), static_cast<int>(hwc.size(1)), CV_32FC2,
                 hwc.data_ptr<float>())
      .clone();
}

double max_difference(const cv::Mat& a, const cv::Mat& b) {
  EXPECT_EQ(a.size(), b.size());
  EXPECT_EQ(a.type(), b.type());
  if (a.size() != b.size() || a.type() != b.type()) return 1e300;
  return cv::norm(a, b, cv::NORM_INF);
}

class RaftPublic : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { set_torch_threads(2); }
  void SetUp() override { MATCHLOC_REQUIRE_SHARED(kIndex); }
};

// The PNG inputs of the reference are the 8-bit images of image1/2.npy: the BGR file through
// the public estimator gives the original's final flow.
TEST_F(RaftPublic, FlowOfBgrImagesMatchesTheOriginal) {
  const auto raft = make_raft_flow(options());
  const cv::Mat flow = raft->estimate(reference_image(0), reference_image(1));
  const double worst = max_difference(flow, to_mat(reference("flow_up_it12.npy")[0]));
  std::cout << "estimate vs flow_up_it12: " << worst << "\n";
  EXPECT_LE(worst, 1e-3);
}

// An image that is not a multiple of 8 is padded by replicating its border, split between the
// sides, and the flow cropped back: the same as padding it by hand first.
TEST_F(RaftPublic, PadsAndCropsAsInputPadder) {
  const cv::Rect crop(0, 0, 250, 187);  // padded by 3 + 3 and 2 + 3
  const cv::Mat a = reference_image(0)(crop), b = reference_image(1)(crop);
  cv::Mat padded_a, padded_b;
  cv::copyMakeBorder(a, padded_a, 2, 3, 3, 3, cv::BORDER_REPLICATE);
  cv::copyMakeBorder(b, padded_b, 2, 3, 3, 3, cv::BORDER_REPLICATE);
  const auto raft = make_raft_flow(options());
  const cv::Mat by_hand = raft->estimate(padded_a, padded_b)(cv::Rect(3, 2, 250, 187));
  EXPECT_LE(max_difference(raft->estimate(a, b), by_hand), 1e-5);
}

TEST_F(RaftPublic, GrayIsReplicatedToThreeChannels) {
  cv::Mat gray_a, gray_b, bgr_a, bgr_b;
  cv::cvtColor(reference_image(0), gray_a, cv::COLOR_BGR2GRAY);
  cv::cvtColor(reference_image(1), gray_b, cv::COLOR_BGR2GRAY);
  cv::cvtColor(gray_a, bgr_a, cv::COLOR_GRAY2BGR);
  cv::cvtColor(gray_b, bgr_b, cv::COLOR_GRAY2BGR);
  const auto raft = make_raft_flow(options());
  EXPECT_LE(max_difference(raft->estimate(gray_a, gray_b), raft->estimate(bgr_a, bgr_b)), 1e-5);
}

// Bilinear sample of a CV_32FC2 map at p, 0 <= p < (cols - 1, rows - 1).
cv::Point2f bilinear(const cv::Mat& map, cv::Point2f p) {
  const int x = static_cast<int>(p.x), y = static_cast<int>(p.y);
  const float tx = p.x - static_cast<float>(x), ty = p.y - static_cast<float>(y);
  cv::Vec2f value(0.f, 0.f);
  for (int dy = 0; dy < 2; ++dy)
    for (int dx = 0; dx < 2; ++dx)
      value += (dx ? tx : 1.f - tx) * (dy ? ty : 1.f - ty) * map.at<cv::Vec2f>(y + dy, x + dx);
  return {value[0], value[1]};
}

TEST_F(RaftPublic, MatcherSamplesTheForwardFlowAndScoresItsRoundTrip) {
  const float tolerance = 2.f;
  const int step = 16;
  const auto matcher = make_raft_matcher(options(), step, tolerance);
  EXPECT_EQ(matcher->name(), "raft");
  cv::Mat gray_a, gray_b;
  cv::cvtColor(reference_image(0), gray_a, cv::COLOR_BGR2GRAY);
  cv::cvtColor(reference_image(1), gray_b, cv::COLOR_BGR2GRAY);
  cv::Mat mask_a(gray_a.size(), CV_8U, cv::Scalar(255));
  mask_a(cv::Rect(0, 0, 128, 192)).setTo(0);  // left half excluded
  const auto a = matcher->prepare(gray_a, mask_a);
  const auto b = matcher->prepare(gray_b, cv::Mat());
  EXPECT_EQ(a->locations().size(), 8u * 12u);

  cv::Mat forward;
  const std::vector<Match> matches = matcher->match_with_flow(*a, *b, &forward);
  const cv::Mat backward = matcher->flow(*b, *a);
  EXPECT_LE(max_difference(forward, matcher->flow(*a, *b)), 1e-6);
  ASSERT_FALSE(matches.empty());
  double worst = 0;
  float low = 1.f, high = 0.f;
  for (const Match& m : matches) {
    EXPECT_GE(m.a.x, 128.f);
    EXPECT_EQ(static_cast<int>(m.a.x) % step, step / 2);
    EXPECT_EQ(static_cast<int>(m.a.y) % step, step / 2);
    const cv::Vec2f f = forward.at<cv::Vec2f>(static_cast<int>(m.a.y), static_cast<int>(m.a.x));
    EXPECT_NEAR(m.b.x, m.a.x + f[0], 1e-3);
    EXPECT_NEAR(m.b.y, m.a.y + f[1], 1e-3);
    // The matcher samples the continuous upsampled field, this the pixels of the map: they
    // differ by a fraction of a pixel where the bilinear field bends between 1/8-grid cells.
    const cv::Point2f round_trip = m.b - m.a + bilinear(backward, m.b);
    const double error = std::hypot(round_trip.x, round_trip.y) / tolerance;
    worst = std::max(worst, std::abs(m.confidence - 1 / (1 + error * error)));
    low = std::min(low, m.confidence);
    high = std::max(high, m.confidence);
  }
  std::cout << "confidence vs the round trip through the maps: " << worst << " (confidence " << low
            << ".." << high << ")\n";
  EXPECT_LE(worst, 0.02);
  EXPECT_GT(high - low, 0.1);  // varies: the check above is not between constants
  EXPECT_EQ(matcher->match(*a, *b).size(), matches.size());
}

TEST_F(RaftPublic, WrongWeightsFilesAreInputErrorsNamingTheFile) {
  const auto expect_input_error = [](const std::string& path) {
    RaftOptions raft = options();
    raft.weights = path;
    matchloc::testing::expect_input_error([&] { make_raft_flow(raft); }, {path});
  };
  const std::string other = shared_path("models/xfeat/xfeat.safetensors").string();
  if (std::filesystem::exists(other)) expect_input_error(other);

  const auto dir = matchloc::testing::temp_dir("raft-weights");
  const std::string truncated = (dir / "raft_truncated.safetensors").string();
  {
    std::ifstream in(weights_file(), std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::ofstream(truncated, std::ios::binary)
        .write(bytes.data(), static_cast<std::streamsize>(bytes.size() / 2));
  }
  expect_input_error(truncated);
  expect_input_error((dir / "missing.safetensors").string());
  std::filesystem::remove_all(dir);
}

TEST_F(RaftPublic, BadOptionsAndImagesAreRejected) {
  RaftOptions raft = options();
  raft.iterations = 0;
  EXPECT_THROW(make_raft_flow(raft), InputError);
  raft = options();
  raft.device = "tpu";
  EXPECT_THROW(make_raft_flow(raft), InputError);
  raft = options();
  raft.weights.clear();
  EXPECT_THROW(make_raft_flow(raft), InputError);
  EXPECT_THROW(make_raft_matcher(options(), 0, 1.f), InputError);
  EXPECT_THROW(make_raft_matcher(options(), 8, 0.f), InputError);

  const auto flow = make_raft_flow(options());
  const cv::Mat image = reference_image(0);
  EXPECT_THROW(flow->estimate(image, image(cv::Rect(0, 0, 200, 192))), std::invalid_argument);
  // Too small for the network: the user's input, named (xfeat does the same).
  testing::expect_input_error(
      [&] { flow->estimate(image(cv::Rect(0, 0, 120, 192)), image(cv::Rect(0, 0, 120, 192))); },
      {"raft", "120x192"});
  cv::Mat wide;
  image.convertTo(wide, CV_16U);
  EXPECT_THROW(flow->estimate(wide, wide), std::invalid_argument);
  const auto matcher = make_raft_matcher(options(), 8, 1.f);
  EXPECT_THROW(matcher->prepare(image, cv::Mat()), std::invalid_argument);  // not gray
}

}  // namespace
}  // namespace matchloc::deep::raft
