// depth: dense optical flow from a matcher's sparse matches (their displacements densified over
// the first image), the refiner's flow input where no dense flow model is used. Lives beside the
// triangulated depth because both spread stage 1's sparse measurements with densify.h.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "depth/densify.h"
#include "matching/matcher.h"

namespace matchloc {

// CV_32FC2 of `size` (image a's): at each pixel of a, the displacement to b, from the matches
// named by `use` (indices into matches, e.g. the stage-1 inliers); NaN farther than
// options.max_distance_px from every one of them. Throws std::invalid_argument for an index
// outside the matches.
cv::Mat flow_from_matches(const std::vector<Match>& matches, const std::vector<int>& use,
                          cv::Size size, const DensifyOptions& options = {});

}  // namespace matchloc
