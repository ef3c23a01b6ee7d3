#include "depth/depth_estimator.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "core/error.h"
#include "matchers/factory.h"

namespace matchloc {
namespace {

class NoDepth final : public DepthEstimator {
 public:
  std::string name() const override { return "none"; }
  cv::Mat estimate(const DepthContext& context) const override {
    return cv::Mat::zeros(context.gray.size(), CV_32F);
  }
};

class TriangulatedDepth final : public DepthEstimator {
 public:
  explicit TriangulatedDepth(const TriangulatedDepthOptions& options) : options_(options) {}
  std::string name() const override { return "triangulated"; }
  cv::Mat estimate(const DepthContext& context) const override {
    cv::Mat depth = cv::Mat::zeros(context.gray.size(), CV_32F);
    if (context.matches == nullptr || context.geometry == nullptr) return depth;
    const std::vector<TriangulatedPoint> points = triangulate_inliers(
        *context.matches, *context.geometry, context.camera, context.side, options_.points);
    if (points.empty()) return depth;
    std::vector<cv::Point2f> pixels;
    cv::Mat inverse(static_cast<int>(points.size()), 1, CV_32F);
    for (std::size_t i = 0; i < points.size(); ++i) {
      pixels.push_back(points[i].pixel);
      inverse.at<float>(static_cast<int>(i)) = static_cast<float>(1.0 / points[i].depth);
    }
    const cv::Mat dense = densify(pixels, inverse, context.gray.size(), options_.densify);
    for (int y = 0; y < depth.rows; ++y) {
      for (int x = 0; x < depth.cols; ++x) {
        const float v = dense.at<float>(y, x);
        if (std::isfinite(v) && v > 0) depth.at<float>(y, x) = 1.f / v;
      }
    }
    normalise_median_depth(depth);
    return depth;
  }

 private:
  TriangulatedDepthOptions options_;
};

}  // namespace

void TriangulatedDepthOptions::validate() const {
  points.validate();
  densify.validate();
}

std::vector<TriangulatedPoint> triangulate_inliers(const std::vector<Match>& matches,
                                                   const MeasuredGeometry& geometry,
                                                   const Camera& camera, PairSide side,
                                                   const TriangulationOptions& options) {
  std::vector<TriangulatedPoint> out;
  for (const TriangulatedMatch& t : triangulate_inliers(matches, geometry, camera, options)) {
    const Match& m = matches[static_cast<std::size_t>(t.match)];
    out.push_back(side == PairSide::a
                      ? TriangulatedPoint{m.a, t.point.z()}
                      : TriangulatedPoint{m.b, (geometry.R * t.point + geometry.direction).z()});
  }
  return out;
}

void normalise_median_depth(cv::Mat& depth) {
  std::vector<float> known;
  for (int y = 0; y < depth.rows; ++y)
    for (int x = 0; x < depth.cols; ++x)
      if (depth.at<float>(y, x) > 0) known.push_back(depth.at<float>(y, x));
  if (known.empty()) return;
  auto mid = known.begin() + static_cast<std::ptrdiff_t>(known.size() / 2);
  std::nth_element(known.begin(), mid, known.end());
  if (*mid > 0) depth /= *mid;
}

// A monocular model's relative inverse depth inverted (z up to scale, and up to the model's
// unknown shift), 0 where it is not positive; median 1 as the triangulated depth.
class MonocularDepthEstimator final : public DepthEstimator {
 public:
  explicit MonocularDepthEstimator(std::unique_ptr<MonocularDepth> model)
      : model_(std::move(model)) {}
  std::string name() const override { return model_->name(); }
  cv::Mat estimate(const DepthContext& context) const override {
    const cv::Mat inverse = model_->inverse_depth(context.gray);
    cv::Mat depth(inverse.size(), CV_32F, cv::Scalar(0));
    for (int y = 0; y < inverse.rows; ++y)
      for (int x = 0; x < inverse.cols; ++x)
        if (const float v = inverse.at<float>(y, x); v > 0) depth.at<float>(y, x) = 1.0f / v;
    normalise_median_depth(depth);
    return depth;
  }

 private:
  std::unique_ptr<MonocularDepth> model_;
};

std::vector<std::string> depth_estimator_names() {
  std::vector<std::string> names = {"none", "triangulated"};
  for (const std::string& name : monocular_depth_names()) names.push_back(name);
  return names;
}

std::unique_ptr<DepthEstimator> make_depth_estimator(const std::string& name,
                                                     const TriangulatedDepthOptions& options) {
  options.validate();
  if (name == "none") return std::make_unique<NoDepth>();
  if (name == "triangulated") return std::make_unique<TriangulatedDepth>(options);
  if (is_monocular_depth_model(name))
    return std::make_unique<MonocularDepthEstimator>(make_monocular_depth(name));
  std::string known;
  for (const std::string& n : depth_estimator_names()) known += (known.empty() ? "" : ", ") + n;
  throw InputError("--depth", "unknown depth source '" + name + "' (known: " + known + ")");
}

}  // namespace matchloc
