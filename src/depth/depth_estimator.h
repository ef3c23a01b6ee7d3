// depth: the depth-map sources of the refiner's inputs, by name. "none" (unknown everywhere) and
// "triangulated" (stage 1's inliers triangulated with the measured pose, densified) are built
// here; "midas" (a learned monocular model) is added where LibTorch is built, by deep/.
#pragma once

#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/camera.h"
#include "depth/densify.h"
#include "matching/matcher.h"
#include "pose/triangulation.h"
#include "pose/two_view.h"

namespace matchloc {

enum class PairSide { a, b };

// What a depth source may use for one image of a pair. A monocular source needs the image and
// the camera only; "triangulated" also needs the pair's matches and measured geometry (null or
// stationary: nothing is known).
struct DepthContext {
  cv::Mat gray;  // 8-bit gray image of `side`
  Camera camera;
  const std::vector<Match>* matches = nullptr;
  const MeasuredGeometry* geometry = nullptr;  // R, direction (b_from_a), inliers into matches
  PairSide side = PairSide::a;
};

class DepthEstimator {
 public:
  virtual ~DepthEstimator() = default;
  virtual std::string name() const = 0;
  // CV_32F of the image's size: camera z up to a scale, 0 where unknown.
  virtual cv::Mat estimate(const DepthContext& context) const = 0;
};

// The "triangulated" source: which inliers count (pose/triangulation.h) and how their depths
// are spread over the image.
struct TriangulatedDepthOptions {
  TriangulationOptions points;
  DensifyOptions densify;
  void validate() const;
};

// A triangulated inlier: its pixel in the image of the side asked for and its z in that camera,
// the baseline being 1 (the measured direction is a unit vector).
struct TriangulatedPoint {
  cv::Point2f pixel;
  double depth = 0;
};

// The stage-1 inliers that pose/triangulation.h keeps, as pixels and depths of one side.
std::vector<TriangulatedPoint> triangulate_inliers(const std::vector<Match>& matches,
                                                   const MeasuredGeometry& geometry,
                                                   const Camera& camera, PairSide side,
                                                   const TriangulationOptions& options = {});

// "none": all 0. "triangulated": the triangulated points' inverse depths densified (densify.h;
// inverse depth is what varies linearly over a plane's image, and it keeps near surfaces sharp)
// and inverted, then scaled so that the median known depth is 1 (relative depth, as a monocular
// model gives it; each image is normalised on its own); 0 where unknown. "midas" (built with
// LibTorch, matchers/factory.h): the model's relative inverse depth inverted, median 1 (up to the
// model's unknown shift too); with random weights, as here, meaningless.
// Throws InputError listing the known names for any other name.
std::unique_ptr<DepthEstimator> make_depth_estimator(const std::string& name,
                                                     const TriangulatedDepthOptions& options = {});
std::vector<std::string> depth_estimator_names();

// Scales the positive values of a depth map so that their median is 1 (nothing when none is).
void normalise_median_depth(cv::Mat& depth);

}  // namespace matchloc
