#include "pose/triangulation.h"

#include <Eigen/Dense>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <stdexcept>

#include "core/error.h"
#include "core/pose.h"

namespace matchloc {

std::vector<cv::Point2f> undistorted(const std::vector<cv::Point2f>& pixels, const Camera& camera) {
  std::vector<cv::Point2f> out;
  if (pixels.empty()) return out;
  const cv::Matx33d K(camera.fx, 0, camera.cx, 0, camera.fy, camera.cy, 0, 0, 1);
  const cv::Mat dist(1, 5, CV_64F, const_cast<double*>(camera.dist.data()));
  cv::undistortPoints(pixels, out, K, camera.has_distortion() ? dist : cv::Mat());
  return out;
}

void TriangulationOptions::validate() const {
  if (!(max_reprojection_px > 0))
    throw InputError("triangulation.max_reprojection_px", "must be positive");
  if (!(min_parallax_deg >= 0 && min_parallax_deg < 90))
    throw InputError("triangulation.min_parallax_deg", "must be in [0, 90)");
}

std::vector<TriangulatedMatch> triangulate_inliers(const std::vector<Match>& matches,
                                                   const MeasuredGeometry& geometry,
                                                   const Camera& camera,
                                                   const TriangulationOptions& options) {
  options.validate();
  std::vector<TriangulatedMatch> out;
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
  const double cos_min = std::cos(options.min_parallax_deg * kPi / 180.0);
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
    out.push_back({geometry.inliers[i], Xa, std::acos(std::min(1.0, c)) * 180.0 / kPi});
  }
  return out;
}

}  // namespace matchloc
