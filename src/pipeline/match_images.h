// pipeline: a picture of one pair's matches, as `matchloc run --save-matches` writes it, to see
// at a glance what the geometry of a pair rests on: the two frames one above the other (side by
// side when they are taller than wide), each match a line between its two ends, green where the
// measured geometry counts it an inlier, red elsewhere.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "matching/matcher.h"
#include "pose/two_view.h"

namespace matchloc {

// The frames `from` (top or left) and `to` as colour, and the matches between them. Every match
// is an outlier where nothing was measured (measured.geometry empty). Throws
// std::invalid_argument when the frames are not 8-bit gray of one size or an inlier index lies
// outside the matches.
cv::Mat draw_pair_matches(const cv::Mat& from_gray, const cv::Mat& to_gray,
                          const std::vector<Match>& matches, const TwoViewResult& measured);

}  // namespace matchloc
