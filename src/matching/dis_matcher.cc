#include "matching/dis_matcher.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "matching/image_checks.h"

namespace matchloc {
namespace {

bool allowed(const cv::Mat& mask, cv::Point2f p) {
  return mask.empty() || mask.at<uchar>(cvRound(p.y), cvRound(p.x)) != 0;
}

// Bilinear sample of a two-channel flow field at p, with 0 <= p < (cols - 1, rows - 1).
cv::Vec2f sample(const cv::Mat& flow, cv::Point2f p) {
  const int x = static_cast<int>(p.x), y = static_cast<int>(p.y);
  const float ax = p.x - static_cast<float>(x), ay = p.y - static_cast<float>(y);
  const cv::Vec2f top = (1.f - ax) * flow.at<cv::Vec2f>(y, x) + ax * flow.at<cv::Vec2f>(y, x + 1);
  const cv::Vec2f bottom =
      (1.f - ax) * flow.at<cv::Vec2f>(y + 1, x) + ax * flow.at<cv::Vec2f>(y + 1, x + 1);
  return (1.f - ay) * top + ay * bottom;
}

// The dominant image shift from a to b (phase correlation at 1/8 resolution): in a turn at
// 1 Hz the whole image moves by hundreds of pixels, beyond what DIS's pyramid recovers alone.
cv::Point2f global_shift(const cv::Mat& a, const cv::Mat& b) {
  constexpr double kScale = 0.125;
  cv::Mat small_a, small_b, window;
  cv::resize(a, small_a, {}, kScale, kScale, cv::INTER_AREA);
  cv::resize(b, small_b, {}, kScale, kScale, cv::INTER_AREA);
  small_a.convertTo(small_a, CV_32F);
  small_b.convertTo(small_b, CV_32F);
  cv::createHanningWindow(window, small_a.size(), CV_32F);
  const cv::Point2d shift = cv::phaseCorrelate(small_a, small_b, window) / kScale;
  return {static_cast<float>(shift.x), static_cast<float>(shift.y)};
}

}  // namespace

std::vector<cv::Point2f> FlowFrame::locations() const {
  std::vector<cv::Point2f> points;
  for (int y = grid_step / 2; y < gray.rows; y += grid_step) {
    for (int x = grid_step / 2; x < gray.cols; x += grid_step) {
      const cv::Point2f p(static_cast<float>(x), static_cast<float>(y));
      if (allowed(mask, p)) points.push_back(p);
    }
  }
  return points;
}

DisMatcher::DisMatcher(int grid_step, float fb_tolerance_px)
    : grid_step_(grid_step), fb_tolerance_px_(fb_tolerance_px) {}

std::shared_ptr<const FrameFeatures> DisMatcher::prepare(const cv::Mat& gray,
                                                         const cv::Mat& mask) const {
  check_image_and_mask(name(), gray, mask);
  auto frame = std::make_shared<FlowFrame>();
  // Clones: the caller may reuse its buffers for the next frame.
  frame->gray = gray.clone();
  frame->mask = mask.clone();
  frame->grid_step = grid_step_;
  return frame;
}

std::vector<Match> DisMatcher::match_shifted(const FlowFrame& a, const FlowFrame& b,
                                             cv::Point2f shift) const {
  // b moved back by the shift, so that the flow left to DIS is small.
  cv::Mat b_shifted;
  const cv::Matx23d back(1, 0, -shift.x, 0, 1, -shift.y);
  cv::warpAffine(b.gray, b_shifted, back, b.gray.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  // DIS keeps per-call state, so each match gets its own instance (cheap to create).
  const auto dis = cv::DISOpticalFlow::create(cv::DISOpticalFlow::PRESET_MEDIUM);
  cv::Mat forward, backward;
  dis->calc(a.gray, b_shifted, forward);
  dis->calc(b_shifted, a.gray, backward);

  const cv::Rect2f inside(0.f, 0.f, static_cast<float>(b.gray.cols - 1),
                          static_cast<float>(b.gray.rows - 1));
  std::vector<Match> matches;
  const std::vector<cv::Point2f> samples = a.locations();
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const cv::Point2f& p = samples[k];
    const cv::Vec2f f = forward.at<cv::Vec2f>(cvRound(p.y), cvRound(p.x));
    const cv::Point2f q_shifted(p.x + f[0], p.y + f[1]), q = q_shifted + shift;
    if (!inside.contains(q_shifted) || !inside.contains(q) || !allowed(b.mask, q)) continue;
    const cv::Vec2f g = sample(backward, q_shifted);
    const float error = std::hypot(f[0] + g[0], f[1] + g[1]) / fb_tolerance_px_;
    matches.push_back({p, q, 1.f / (1.f + error * error), static_cast<int>(k), Match::kNoFeature});
  }
  return matches;
}

std::vector<Match> DisMatcher::match(const FrameFeatures& a, const FrameFeatures& b) const {
  const auto& fa = features_of<FlowFrame>(name(), a);
  const auto& fb = features_of<FlowFrame>(name(), b);
  if (fa.gray.size() != fb.gray.size())
    throw std::invalid_argument("dis: the two images differ in size");

  std::vector<Match> matches = match_shifted(fa, fb, {0.f, 0.f});
  const cv::Point2f shift = global_shift(fa.gray, fb.gray);
  if (std::hypot(shift.x, shift.y) < static_cast<float>(grid_step_)) return matches;
  // Phase correlation can lock onto the wrong peak: keep whichever flow is more consistent.
  std::vector<Match> shifted = match_shifted(fa, fb, shift);
  const auto consistent = [](const std::vector<Match>& ms) {
    return std::count_if(ms.begin(), ms.end(), [](const Match& m) { return m.confidence >= 0.5f; });
  };
  return consistent(shifted) > consistent(matches) ? shifted : matches;
}

}  // namespace matchloc
