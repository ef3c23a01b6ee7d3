#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "depth/depth_estimator.h"
#include "depth/match_flow.h"
#include "io/image.h"
#include "matchers/factory.h"
#include "pose/two_view.h"
#include "support/shared_data.h"
#include "synth/synth.h"

namespace matchloc {
namespace {

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

// Measured on 2 cores, seed 4, pair 1 -> 2 (7.9 m apart, 63 sift matches, 59 inliers):
// triangulated depth median relative error 0.083 (a) / 0.058 (b), coverage 0.30 / 0.33 of the
// surface pixels; flow from the inliers median end-point error 2.13 px, coverage 0.89. At 320x240
// and 1 Hz sift keeps only 40-70 matches per pair, so coverage stays near a third; other seeds
// and pairs give 0.04-0.5 relative error and 1.5-6 px (large motions, few matches).
const int kPair = 1;

// Frames kPair and kPair + 1 of a small synthetic sequence matched with sift (the hood masked),
// measured.
struct MeasuredPair {
  std::filesystem::path dir;
  Camera camera;
  cv::Mat gray_a, gray_b, body;
  std::vector<Match> matches;
  TwoViewResult two_view;
};

const MeasuredPair& measured_pair() {
  static const MeasuredPair pair = [] {
    MeasuredPair p;
    synth::SynthOptions options;
    options.seed = 4;
    options.frames = 6;
    options.width = 320;
    options.height = 240;
    p.dir = testing::temp_dir("depth") / "sequence";
    synth::write_sequence(p.dir.string(), options);
    p.camera = synth::synth_camera(options);
    p.gray_a = io::load_gray((p.dir / ("images/" + synth::frame_name(kPair) + ".png")).string());
    p.gray_b =
        io::load_gray((p.dir / ("images/" + synth::frame_name(kPair + 1) + ".png")).string());
    p.body = cv::imread((p.dir / "body_mask.png").string(), cv::IMREAD_GRAYSCALE);
    const cv::Mat allowed = p.body == 0;
    const auto matcher = make_matcher("sift");
    p.matches =
        matcher->match(*matcher->prepare(p.gray_a, allowed), *matcher->prepare(p.gray_b, allowed));
    p.two_view = estimate_two_view(p.matches, p.camera, TwoViewOptions{});
    return p;
  }();
  return pair;
}

struct DepthScore {
  double median_relative_error = NAN, coverage = 0;
};

// Both maps scaled to median 1 over the pixels known in both; coverage: the share of the pixels
// with a true depth (not sky, not hood) where the estimate is known.
DepthScore score_depth(const cv::Mat& estimate, const cv::Mat& truth, const cv::Mat& body) {
  std::vector<double> e, g;
  int surface = 0;
  for (int y = 0; y < truth.rows; ++y) {
    for (int x = 0; x < truth.cols; ++x) {
      if (!(truth.at<float>(y, x) > 0) || body.at<uchar>(y, x) != 0) continue;
      ++surface;
      if (estimate.at<float>(y, x) > 0) {
        e.push_back(estimate.at<float>(y, x));
        g.push_back(truth.at<float>(y, x));
      }
    }
  }
  DepthScore score;
  if (e.empty()) return score;
  const double me = median(e), mg = median(g);
  std::vector<double> rel;
  for (std::size_t i = 0; i < e.size(); ++i)
    rel.push_back(std::abs(e[i] / me - g[i] / mg) / (g[i] / mg));
  score.median_relative_error = median(rel);
  score.coverage = static_cast<double>(e.size()) / surface;
  return score;
}

void expect_depth_close(PairSide side, const std::string& truth_file) {
  const MeasuredPair& p = measured_pair();
  ASSERT_TRUE(p.two_view.geometry.has_value());
  DepthContext context;
  context.gray = side == PairSide::a ? p.gray_a : p.gray_b;
  context.camera = p.camera;
  context.matches = &p.matches;
  context.geometry = &*p.two_view.geometry;
  context.side = side;
  const cv::Mat depth = make_depth_estimator("triangulated")->estimate(context);
  ASSERT_EQ(depth.type(), CV_32F);
  ASSERT_EQ(depth.size(), context.gray.size());
  const DepthScore score =
      score_depth(depth, synth::read_depth((p.dir / truth_file).string()), p.body);
  std::cout << "triangulated depth: median relative error " << score.median_relative_error
            << ", coverage " << score.coverage << "\n";
  EXPECT_LT(score.median_relative_error, 0.15);
  EXPECT_GT(score.coverage, 0.2);
}

TEST(DepthTriangulated, FirstImageMatchesTrueDepth) {
  expect_depth_close(PairSide::a, "depth/" + synth::frame_name(kPair) + ".png");
}

TEST(DepthTriangulated, SecondImageMatchesTrueDepth) {
  expect_depth_close(PairSide::b, "depth/" + synth::frame_name(kPair + 1) + ".png");
}

// Before normalisation the points of both sides are in one unit (the unit baseline): the true
// depth over the triangulated one is the same scale (the pair's baseline in metres) in a and b.
TEST(DepthTriangulated, BothSidesShareTheBaselineUnit) {
  const MeasuredPair& p = measured_pair();
  ASSERT_TRUE(p.two_view.geometry.has_value());
  double scale[2];
  for (PairSide side : {PairSide::a, PairSide::b}) {
    const cv::Mat truth = synth::read_depth(
        (p.dir / ("depth/" + synth::frame_name(kPair + (side == PairSide::b)) + ".png")).string());
    std::vector<double> ratio;
    for (const TriangulatedPoint& t :
         triangulate_inliers(p.matches, *p.two_view.geometry, p.camera, side)) {
      const float g = truth.at<float>(static_cast<int>(std::lround(t.pixel.y)),
                                      static_cast<int>(std::lround(t.pixel.x)));
      if (g > 0) ratio.push_back(g / t.depth);
    }
    ASSERT_GE(ratio.size(), 10u);
    scale[side == PairSide::b] = median(ratio);
  }
  std::cout << "baseline from depth a " << scale[0] << " m, from depth b " << scale[1] << " m\n";
  EXPECT_NEAR(scale[1] / scale[0], 1.0, 0.05);
}

TEST(DepthTriangulated, MedianIsOneAndUnknownIsZero) {
  const MeasuredPair& p = measured_pair();
  ASSERT_TRUE(p.two_view.geometry.has_value());
  DepthContext context{p.gray_a, p.camera, &p.matches, &*p.two_view.geometry, PairSide::a};
  const cv::Mat depth = make_depth_estimator("triangulated")->estimate(context);
  std::vector<double> known;
  for (int y = 0; y < depth.rows; ++y)
    for (int x = 0; x < depth.cols; ++x)
      if (depth.at<float>(y, x) > 0) known.push_back(depth.at<float>(y, x));
  ASSERT_FALSE(known.empty());
  EXPECT_NEAR(median(known), 1.0, 1e-3);
  EXPECT_LT(known.size(), depth.total());  // the hood and the sky stay unknown
  // Without a measured geometry nothing is known.
  DepthContext bare{p.gray_a, p.camera, &p.matches, nullptr, PairSide::a};
  EXPECT_EQ(cv::countNonZero(make_depth_estimator("triangulated")->estimate(bare)), 0);
  EXPECT_EQ(cv::countNonZero(make_depth_estimator("none")->estimate(context)), 0);
}

TEST(DepthTriangulated, UnknownNameListsTheKnownOnes) {
  try {
    make_depth_estimator("midas-typo");
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("triangulated"), std::string::npos) << e.what();
  }
}

// "midas": the model's inverse depth inverted and scaled to median 1 (meaningless values with
// the random weights here, but the plumbing and the inversion are checked).
TEST(DepthMidas, InvertsTheModelsInverseDepthOrSaysWhatIsMissing) {
  cv::Mat gray(96, 128, CV_8U);
  cv::randu(gray, 0, 255);
  cv::GaussianBlur(gray, gray, {0, 0}, 3);
  DepthContext context;
  context.gray = gray;
  context.camera.fx = context.camera.fy = 100;
  context.camera.cx = 64;
  context.camera.cy = 48;
  context.camera.width = 128;
  context.camera.height = 96;
#ifdef MATCHLOC_WITH_TORCH
  const cv::Mat depth = make_depth_estimator("midas")->estimate(context);
  ASSERT_EQ(depth.type(), CV_32F);
  ASSERT_EQ(depth.size(), gray.size());
  const cv::Mat inverse = make_monocular_depth("midas")->inverse_depth(gray);
  std::vector<double> known, products;
  for (int y = 0; y < depth.rows; ++y)
    for (int x = 0; x < depth.cols; ++x) {
      const float d = depth.at<float>(y, x), v = inverse.at<float>(y, x);
      EXPECT_EQ(d > 0, v > 0) << x << "," << y;
      if (d > 0) {
        known.push_back(d);
        products.push_back(d * v);  // the one scale of the median normalisation
      }
    }
  ASSERT_GT(known.size(), 10u);  // the random weights' map is mostly 0 (ReLU): unknown there
  EXPECT_NEAR(median(known), 1.0, 1e-3);
  const auto [lo, hi] = std::minmax_element(products.begin(), products.end());
  EXPECT_NEAR(*lo / *hi, 1.0, 1e-5);
#else
  try {
    make_depth_estimator("midas");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("LibTorch"), std::string::npos) << e.what();
  }
#endif
}

TEST(FlowFromMatches, InlierFlowMatchesTrueFlow) {
  const MeasuredPair& p = measured_pair();
  ASSERT_TRUE(p.two_view.geometry.has_value());
  const cv::Mat flow = flow_from_matches(p.matches, p.two_view.geometry->inliers, p.gray_a.size());
  ASSERT_EQ(flow.type(), CV_32FC2);
  const cv::Mat truth =
      synth::read_flow((p.dir / ("flow/" + synth::frame_name(kPair) + ".flo")).string());
  std::vector<double> epe;
  int truth_known = 0;
  for (int y = 0; y < flow.rows; ++y) {
    for (int x = 0; x < flow.cols; ++x) {
      const cv::Vec2f t = truth.at<cv::Vec2f>(y, x), f = flow.at<cv::Vec2f>(y, x);
      if (!synth::flow_known(t) || p.body.at<uchar>(y, x) != 0) continue;
      ++truth_known;
      if (std::isfinite(f[0]) && std::isfinite(f[1])) epe.push_back(cv::norm(f - t));
    }
  }
  ASSERT_FALSE(epe.empty());
  const double median_epe = median(epe), coverage = static_cast<double>(epe.size()) / truth_known;
  std::cout << "flow from matches: median end-point error " << median_epe << " px, coverage "
            << coverage << "\n";
  EXPECT_LT(median_epe, 3.0);
  EXPECT_GT(coverage, 0.7);
}

TEST(FlowFromMatches, UnknownFarFromEveryMatch) {
  const std::vector<Match> matches = {{{10, 10}, {13, 14}, 1.f, -1, -1}};
  const cv::Mat flow = flow_from_matches(matches, {0}, cv::Size(100, 100));
  EXPECT_NEAR(flow.at<cv::Vec2f>(10, 10)[0], 3.f, 1e-4);
  EXPECT_NEAR(flow.at<cv::Vec2f>(12, 12)[1], 4.f, 1e-4);
  EXPECT_TRUE(std::isnan(flow.at<cv::Vec2f>(90, 90)[0]));
  EXPECT_THROW(flow_from_matches(matches, {1}, cv::Size(100, 100)), std::invalid_argument);
}

}  // namespace
}  // namespace matchloc
