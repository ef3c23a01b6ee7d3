#include "depth/depth_estimator.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "core/error.h"
#include "matchers/factory.h"

namespace matchloc {
namespace {

std::vector<cv::Point2f> undistorted(const std::vector<cv::Point2f>& pixels, const Camera& camera) {
  std::vector<cv::Point2f> out;
  if (pixels.empty()) return out;
  const cv::Matx33d K(camera.fx, 0, camera.cx, 0, camera.fy, camera.cy, 0, 0, 1);
  const cv::Mat dist(1, 5, CV_64F, const_cast<double*>(camera.dist.data()));
  cv::undistortPoints(pixels, out, K, camera.has_distortion() ? dist : cv::Mat());
  return out;  // normalised coordinates
}

class NoDepth final : public DepthEstimator {
 public:
  std::string name() const override { return "none"; }
  cv::Mat estimate(const DepthContext& context) const override {
    return cv::Mat::zeros(context.gray.size(), CV_32F);
  }
};

class TriangulatedDepth final : public DepthEstimator {
 public:
  explicit TriangulatedDepth(const TriangulationOptions& options) : options_(options) {}
  std::string name() const override { return "triangulated"; }
  cv::Mat estimate(const DepthContext& context) const override {
    cv::Mat depth = cv::Mat::zeros(context.gray.size(), CV_32F);
    if (context.matches == nullptr || context.geometry == nullptr) return depth;
    const std::vector<TriangulatedPoint> points = triangulate_inliers(
        *context.matches, *context.geometry, context.camera, context.side, options_);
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
  TriangulationOptions options_;
};

}  // namespace

void TriangulationOptions::validate() const {
  if (!(max_reprojection_px > 0))
    throw InputError("triangulation.max_reprojection_px", "must be positive");
  if (!(min_parallax_deg >= 0 && min_parallax_deg < 90))
    throw InputError("triangulation.min_parallax_deg", "must be in [0, 90)");
  densify.validate();
}

std::vector<TriangulatedPoint> triangulate_inliers(const std::vector<Match>& matches,
                                                   const MeasuredGeometry& geometry,
                                                   const Camera& camera, PairSide side,
                                                   const TriangulationOptions& options) {
  options.validate();
  std::vector<TriangulatedPoint> out;
  if (geometry.model != GeometryModel::essential || !(geometry.direction.norm() > 0)) return out;
  std::vector<cv::Point2f> pa, pb;
  for (int i : geometry.inliers) {
    if (i < 0 || i >= static_cast<int>(matches.size()))
      throw std::invalid_argument("triangulate_inliers: an inlier index outside the matches");
    pa.push_back(matches[static_cast<std::size_t>(i)].a);
    pb.push_back(matches[static_cast<std::size_t>(i)].b);
  }
  const std::vector<cv::Point2f> na = undistorted(pa, camera), nb = undistorted(pb, camera);
  const Eigen::Matrix3d& R = geometry.R;
  const Eigen::Vector3d t = geometry.direction.normalized();
  const Eigen::Vector3d centre_b = -R.transpose() * t;  // in camera a
  const double cos_min = std::cos(options.min_parallax_deg * 3.14159265358979323846 / 180.0);
  Eigen::Matrix<double, 3, 4> Pa = Eigen::Matrix<double, 3, 4>::Zero(), Pb;
  Pa.leftCols<3>().setIdentity();
  Pb.leftCols<3>() = R;
  Pb.col(3) = t;
  for (std::size_t i = 0; i < na.size(); ++i) {
    Eigen::Matrix4d A;
    A.row(0) = na[i].x * Pa.row(2) - Pa.row(0);
    A.row(1) = na[i].y * Pa.row(2) - Pa.row(1);
    A.row(2) = nb[i].x * Pb.row(2) - Pb.row(0);
    A.row(3) = nb[i].y * Pb.row(2) - Pb.row(1);
    const Eigen::JacobiSVD<Eigen::Matrix4d> svd(A, Eigen::ComputeFullV);
    const Eigen::Vector4d h = svd.matrixV().col(3);
    if (std::abs(h(3)) < 1e-12) continue;
    const Eigen::Vector3d Xa = h.head<3>() / h(3);
    const Eigen::Vector3d Xb = R * Xa + t;
    if (!(Xa.z() > 0) || !(Xb.z() > 0)) continue;
    const double ea = std::hypot(camera.fx * (Xa.x() / Xa.z() - na[i].x),
                                 camera.fy * (Xa.y() / Xa.z() - na[i].y));
    const double eb = std::hypot(camera.fx * (Xb.x() / Xb.z() - nb[i].x),
                                 camera.fy * (Xb.y() / Xb.z() - nb[i].y));
    if (ea > options.max_reprojection_px || eb > options.max_reprojection_px) continue;
    const double c = Xa.normalized().dot((Xa - centre_b).normalized());
    if (c > cos_min) continue;
    out.push_back(side == PairSide::a ? TriangulatedPoint{pa[i], Xa.z()}
                                      : TriangulatedPoint{pb[i], Xb.z()});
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
                                                     const TriangulationOptions& options) {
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
