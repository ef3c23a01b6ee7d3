// Dense matcher: DIS optical flow in both directions, sampled on a grid, confidence from the
// forward-backward consistency. Large global image motion (turns) is taken out first by phase
// correlation.
#pragma once

#include "matching/matcher.h"

namespace matchloc {

struct FlowFrame final : FrameFeatures {
  cv::Mat gray, mask;  // mask: empty or non-zero where the flow may be sampled
  int grid_step = 8;
  std::vector<cv::Point2f> locations() const override;
};

class DisMatcher final : public Matcher {
 public:
  DisMatcher(int grid_step, float fb_tolerance_px);
  std::string name() const override { return "dis"; }
  std::shared_ptr<const FrameFeatures> prepare(const cv::Mat& gray,
                                               const cv::Mat& mask) const override;
  std::vector<Match> match(const FrameFeatures& a, const FrameFeatures& b) const override;

 private:
  // Matches from the flow between a and b moved back by `shift`.
  std::vector<Match> match_shifted(const FlowFrame& a, const FlowFrame& b, cv::Point2f shift) const;

  int grid_step_;
  float fb_tolerance_px_;
};

}  // namespace matchloc
