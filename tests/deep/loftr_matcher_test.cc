// The LoFTR matchers through their public factory: cropping, masks, confidence, refinement
// accuracy on a real KITTI pair against the ground-truth epipolar geometry, and bad input.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "core/error.h"
#include "deep/loftr/loftr.h"
#include "deep/runtime.h"
#include "io/sequence.h"
#include "matching/allocator.h"
#include "support/input_error.h"
#include "support/shared_data.h"

namespace matchloc::deep {
namespace {

using testing::shared_path;

const char* kCoarseWeights = "models/coarse-loftr/coarse_loftr.safetensors";
const char* kOutdoorWeights = "models/loftr-outdoor-random/loftr_outdoor_random_q8.safetensors";

std::unique_ptr<Matcher> matcher(LoftrVariant variant, bool refine, float threshold = 0.f) {
  LoftrOptions options;
  options.variant = variant;
  options.weights =
      shared_path(variant == LoftrVariant::coarse ? kCoarseWeights : kOutdoorWeights).string();
  options.refine = refine;
  options.threshold = threshold;
  return make_loftr_matcher(options);
}

// KITTI 07 frames 0 and 10 (1 s, 0.13 rad of yaw, 1.3 m forward) with their ground truth.
struct KittiPair {
  cv::Mat a, b;
  Eigen::Matrix3d fundamental;  // x_b^T F x_a = 0 in pixels

  KittiPair() {
    io::ReadOptions read;
    read.format = io::InputFormat::kitti;
    const io::Sequence kitti = io::read_sequences(shared_path("data/kitti").string(), read)[0];
    a = cv::imread(kitti.frames[0].image_path, cv::IMREAD_GRAYSCALE);
    b = cv::imread(kitti.frames[10].image_path, cv::IMREAD_GRAYSCALE);
    const Pose b_from_a = (*kitti.ground_truth)[10].inverse() * (*kitti.ground_truth)[0];
    Eigen::Matrix3d t_cross;
    t_cross << 0, -b_from_a.t.z(), b_from_a.t.y(), b_from_a.t.z(), 0, -b_from_a.t.x(),
        -b_from_a.t.y(), b_from_a.t.x(), 0;
    Eigen::Matrix3d K;
    K << kitti.camera.fx, 0, kitti.camera.cx, 0, kitti.camera.fy, kitti.camera.cy, 0, 0, 1;
    fundamental = K.inverse().transpose() * t_cross * b_from_a.R * K.inverse();
  }

  // Distance of each match's b to the epipolar line of its a, pixels; sorted.
  std::vector<double> epipolar_errors(const std::vector<Match>& matches) const {
    std::vector<double> errors;
    for (const Match& m : matches) {
      const Eigen::Vector3d line = fundamental * Eigen::Vector3d(m.a.x, m.a.y, 1);
      errors.push_back(std::abs(line.dot(Eigen::Vector3d(m.b.x, m.b.y, 1))) /
                       line.head<2>().norm());
    }
    std::sort(errors.begin(), errors.end());
    return errors;
  }
};

std::vector<Match> match_pair(const Matcher& m, const cv::Mat& a, const cv::Mat& b,
                              const cv::Mat& mask_a = {}, const cv::Mat& mask_b = {}) {
  return m.match(*m.prepare(a, mask_a), *m.prepare(b, mask_b));
}

class LoftrMatcher : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    set_torch_threads(2);
    keep_freed_memory_for_reuse();
  }

  // The pair, loaded once; small: resized to 640 x 192 as the reference tensors.
  static const KittiPair& pair() {
    static const KittiPair loaded;
    return loaded;
  }
  static const cv::Mat& small(const cv::Mat& image) {
    static std::map<const uchar*, cv::Mat> resized;
    cv::Mat& out = resized[image.data];
    if (out.empty()) cv::resize(image, out, cv::Size(640, 192), 0, 0, cv::INTER_AREA);
    return out;
  }
};

TEST_F(LoftrMatcher, RefinementBringsCoarseMatchesOntoTheEpipolarLines) {
  MATCHLOC_REQUIRE_SHARED(kCoarseWeights);
  MATCHLOC_REQUIRE_SHARED("data/kitti/poses/07.txt");
  const KittiPair& kitti = pair();
  const std::vector<Match> cells =
      match_pair(*matcher(LoftrVariant::coarse, false), kitti.a, kitti.b);
  const std::vector<Match> refined =
      match_pair(*matcher(LoftrVariant::coarse, true), kitti.a, kitti.b);
  const std::vector<double> cell_errors = kitti.epipolar_errors(cells);
  const std::vector<double> refined_errors = kitti.epipolar_errors(refined);
  ASSERT_GE(cells.size(), 10u);
  const double cell_median = cell_errors[cell_errors.size() / 2];
  const double refined_median = refined_errors[refined_errors.size() / 2];
  const double refined_80 = refined_errors[refined_errors.size() * 8 / 10];
  std::printf(
      "  cells: %zu matches, median epipolar error %.2f px; refined: %zu matches, median "
      "%.2f px, 80th percentile %.2f px\n",
      cells.size(), cell_median, refined.size(), refined_median, refined_80);
  // Up to four tracked corners per cell; measured: 691 cells, median 3.7 px; 831 refined
  // matches, median 0.47 px, 80 % within 0.85 px (the ground truth itself is not exact).
  EXPECT_GT(refined.size(), cells.size());
  EXPECT_GT(cell_median, 2.0);
  EXPECT_LT(refined_median, 0.6);
  EXPECT_LT(refined_80, 1.2);
}

TEST_F(LoftrMatcher, CropsToWholeCellsAndKeepsTheImagePixels) {
  MATCHLOC_REQUIRE_SHARED(kCoarseWeights);
  MATCHLOC_REQUIRE_SHARED("data/kitti/poses/07.txt");
  const auto m = matcher(LoftrVariant::coarse, false);
  // KITTI's 1226 x 370: 76 x 23 cells of 16 px, 1216 x 368 pixels.
  const std::vector<cv::Point2f> cells = m->prepare(pair().a, {})->locations();
  ASSERT_EQ(cells.size(), 76u * 23u);
  EXPECT_EQ(cells.front(), cv::Point2f(8, 8));
  EXPECT_EQ(cells.back(), cv::Point2f(1208, 360));
  // The same pixels matched from an image and from its crop to whole cells.
  cv::Mat a, b;
  cv::resize(pair().a, a, cv::Size(650, 200), 0, 0, cv::INTER_AREA);
  cv::resize(pair().b, b, cv::Size(650, 200), 0, 0, cv::INTER_AREA);
  const std::vector<Match> full = match_pair(*m, a, b);
  const cv::Rect crop(0, 0, 640, 192);
  const std::vector<Match> cropped = match_pair(*m, a(crop).clone(), b(crop).clone());
  ASSERT_FALSE(full.empty());
  ASSERT_EQ(full.size(), cropped.size());
  for (std::size_t k = 0; k < full.size(); ++k) {
    EXPECT_EQ(full[k].a, cropped[k].a);
    EXPECT_EQ(full[k].b, cropped[k].b);
  }
}

TEST_F(LoftrMatcher, DropsMatchesOutsideTheMasks) {
  MATCHLOC_REQUIRE_SHARED(kCoarseWeights);
  MATCHLOC_REQUIRE_SHARED("data/kitti/poses/07.txt");
  const cv::Mat &a = small(pair().a), &b = small(pair().b);
  cv::Mat left_out(a.size(), CV_8U, cv::Scalar(255));
  left_out.colRange(0, 320).setTo(0);
  for (bool refine : {false, true}) {
    const auto m = matcher(LoftrVariant::coarse, refine);
    const auto frame_a = m->prepare(a, {}), frame_b = m->prepare(b, {});
    const std::vector<Match> all = m->match(*frame_a, *frame_b);
    const std::vector<Match> masked_a = m->match(*m->prepare(a, left_out), *frame_b);
    const std::vector<Match> masked_b = m->match(*frame_a, *m->prepare(b, left_out));
    ASSERT_FALSE(masked_a.empty());
    ASSERT_FALSE(masked_b.empty());
    EXPECT_LT(masked_a.size(), all.size());
    EXPECT_LT(masked_b.size(), all.size());
    for (const Match& match : masked_a) EXPECT_GE(match.a.x, 319.5f) << "refine " << refine;
    for (const Match& match : masked_b) EXPECT_GE(match.b.x, 319.5f) << "refine " << refine;
  }
}

// The dual-softmax value a confidence was mapped from: conf^(ln 0.5 / ln threshold).
double raw_conf(const Match& m, double threshold) {
  return std::exp(std::log(m.confidence) * std::log(threshold) / std::log(0.5));
}

TEST_F(LoftrMatcher, ConfidenceIsOneHalfAtTheThreshold) {
  MATCHLOC_REQUIRE_SHARED(kCoarseWeights);
  MATCHLOC_REQUIRE_SHARED("data/kitti/poses/07.txt");
  const cv::Mat &a = small(pair().a), &b = small(pair().b);
  const std::vector<Match> strict = match_pair(*matcher(LoftrVariant::coarse, false, 0.2f), a, b);
  const std::vector<Match> loose = match_pair(*matcher(LoftrVariant::coarse, false, 0.05f), a, b);
  ASSERT_FALSE(strict.empty());
  ASSERT_GT(loose.size(), strict.size());
  for (const Match& m : strict) {
    EXPECT_GT(m.confidence, 0.5f);
    EXPECT_LE(m.confidence, 1.f);
  }
  for (const Match& m : loose) EXPECT_GT(m.confidence, 0.5f);
  // The same cells at both thresholds, with the same conf behind their confidences.
  for (const Match& m : strict) {
    const auto same = std::find_if(loose.begin(), loose.end(),
                                   [&](const Match& l) { return l.a == m.a && l.b == m.b; });
    ASSERT_NE(same, loose.end());
    EXPECT_NEAR(raw_conf(*same, 0.05), raw_conf(m, 0.2), 1e-5);
    EXPECT_GT(raw_conf(m, 0.2), 0.2);
  }
  // loftr-coarse's default threshold is 0.01.
  EXPECT_EQ(match_pair(*matcher(LoftrVariant::coarse, false, 0.f), a, b).size(),
            match_pair(*matcher(LoftrVariant::coarse, false, 0.01f), a, b).size());
}

TEST_F(LoftrMatcher, FullModelRefinesWithinHalfAFineWindow) {
  MATCHLOC_REQUIRE_SHARED(kOutdoorWeights);
  MATCHLOC_REQUIRE_SHARED("data/kitti/poses/07.txt");
  // Random weights: the matches mean nothing, but the fine level moves b by at most
  // (window / 2) * 2 = 4 px from the cell's corner, where a stays.
  cv::Mat a, b;
  cv::resize(pair().a, a, cv::Size(160, 64), 0, 0, cv::INTER_AREA);
  cv::resize(pair().b, b, cv::Size(160, 64), 0, 0, cv::INTER_AREA);
  const std::vector<Match> cells = match_pair(*matcher(LoftrVariant::full, false, 0.02f), a, b);
  const std::vector<Match> fine = match_pair(*matcher(LoftrVariant::full, true, 0.02f), a, b);
  std::printf("  %zu matches\n", fine.size());
  ASSERT_FALSE(cells.empty());
  ASSERT_EQ(cells.size(), fine.size());
  const cv::Point2f half_cell(4, 4);
  for (std::size_t k = 0; k < cells.size(); ++k) {
    EXPECT_EQ(fine[k].a, cells[k].a - half_cell);
    const cv::Point2f shift = fine[k].b - (cells[k].b - half_cell);
    EXPECT_LE(std::max(std::abs(shift.x), std::abs(shift.y)), 4.f);
    EXPECT_EQ(fine[k].confidence, cells[k].confidence);
  }
}

struct OtherFeatures final : FrameFeatures {
  std::vector<cv::Point2f> locations() const override { return {}; }
};

TEST_F(LoftrMatcher, RejectsBadOptionsAndInputs) {
  MATCHLOC_REQUIRE_SHARED(kCoarseWeights);
  MATCHLOC_REQUIRE_SHARED(kOutdoorWeights);
  LoftrOptions options;
  EXPECT_THROW(make_loftr_matcher(options), InputError);  // no weights file
  options.weights = shared_path(kOutdoorWeights).string();
  // The full model's weights for the coarse one.
  testing::expect_input_error([&] { make_loftr_matcher(options); }, {options.weights});
  options.weights = shared_path(kCoarseWeights).string();
  for (float threshold : {-0.1f, 1.f, NAN}) {
    options.threshold = threshold;
    EXPECT_THROW(make_loftr_matcher(options), InputError) << threshold;
  }
  options.threshold = 0.2f;
  options.device = "tpu";
  EXPECT_THROW(make_loftr_matcher(options), InputError);

  const auto m = matcher(LoftrVariant::coarse, true);
  EXPECT_THROW(m->prepare(cv::Mat(15, 64, CV_8U, cv::Scalar(0)), {}), InputError);
  EXPECT_THROW(m->prepare(cv::Mat(64, 64, CV_32F, cv::Scalar(0)), {}), std::invalid_argument);
  EXPECT_THROW(m->prepare(cv::Mat(64, 64, CV_8U, cv::Scalar(0)), cv::Mat(32, 32, CV_8U)),
               std::invalid_argument);
  const auto own = m->prepare(cv::Mat(64, 64, CV_8U, cv::Scalar(0)), {});
  EXPECT_THROW(m->match(*own, OtherFeatures()), std::invalid_argument);
  // A blank image has no texture to match, and nothing to refine.
  EXPECT_TRUE(m->match(*own, *own).empty());
}

}  // namespace
}  // namespace matchloc::deep
