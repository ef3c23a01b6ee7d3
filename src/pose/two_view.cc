#include "pose/two_view.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <stdexcept>

#include "core/error.h"
#include "pose/pure_rotation.h"
#include "pose/relative_pose_refinement.h"

namespace matchloc {
namespace {

// In the order of the enums.
constexpr const char* kMethodNames[] = {"ransac", "magsac", "gc-ransac"};
constexpr const char* kPathNames[] = {"essential", "no_overlap", "degenerate", "stationary"};

int opencv_method(RobustMethod method) {
  switch (method) {
    case RobustMethod::magsac:
      return cv::USAC_MAGSAC;
    case RobustMethod::gc_ransac:
      return cv::USAC_ACCURATE;
    case RobustMethod::ransac:
      break;
  }
  return cv::RANSAC;
}

cv::Mat camera_matrix(const Camera& camera) {
  cv::Mat K;
  cv::eigen2cv(camera.K(), K);
  return K;
}

// Pixel positions of the confident matches in an ideal pinhole camera with the same K, so that
// the RANSAC threshold keeps its meaning in pixels.
void confident_points(const std::vector<Match>& matches, const Camera& camera, float min_confidence,
                      std::vector<cv::Point2d>& a, std::vector<cv::Point2d>& b) {
  for (const Match& m : matches) {
    if (m.confidence < min_confidence) continue;
    a.emplace_back(m.a);
    b.emplace_back(m.b);
  }
  if (!camera.has_distortion() || a.empty()) return;
  const cv::Mat K = camera_matrix(camera);
  const cv::Mat dist(camera.dist.size(), 1, CV_64F, const_cast<double*>(camera.dist.data()));
  cv::undistortPoints(std::vector<cv::Point2d>(a), a, K, dist, cv::noArray(), K);
  cv::undistortPoints(std::vector<cv::Point2d>(b), b, K, dist, cv::noArray(), K);
}

// R and unit t from E and the points, with the inliers that pass the cheirality check, or
// nothing when E could not be estimated.
bool essential_pose(const std::vector<cv::Point2d>& a, const std::vector<cv::Point2d>& b,
                    const Camera& camera, const PoseOptions& options, RelativePose& pose,
                    std::vector<uchar>& inliers) {
  if (a.size() < 5) return false;  // the five-point solver's minimum
  const cv::Mat K = camera_matrix(camera);
  cv::Mat mask;
  const cv::Mat E = cv::findEssentialMat(a, b, K, opencv_method(options.method), options.prob,
                                         options.threshold_px, options.max_iterations, mask);
  // Several solutions come stacked when the sample is minimal; the first is the best.
  if (E.rows < 3 || E.cols != 3) return false;
  cv::Mat R, t;
  cv::recoverPose(E.rowRange(0, 3), a, b, K, R, t, mask);
  cv::cv2eigen(R, pose.R);
  cv::cv2eigen(t, pose.t);
  inliers.assign(mask.begin<uchar>(), mask.end<uchar>());
  return pose.R.allFinite() && pose.t.allFinite();
}

// The correspondences in homogeneous normalised camera coordinates.
Rays rays_of(const std::vector<cv::Point2d>& a, const std::vector<cv::Point2d>& b,
             const Camera& camera) {
  const auto column = [&](const cv::Point2d& p) {
    return Eigen::Vector3d((p.x - camera.cx) / camera.fx, (p.y - camera.cy) / camera.fy, 1.0);
  };
  Rays rays{Eigen::Matrix3Xd(3, a.size()), Eigen::Matrix3Xd(3, b.size())};
  for (std::size_t i = 0; i < a.size(); ++i) {
    rays.a.col(static_cast<Eigen::Index>(i)) = column(a[i]);
    rays.b.col(static_cast<Eigen::Index>(i)) = column(b[i]);
  }
  return rays;
}

template <typename Keep>
Rays select(const Rays& rays, Keep keep) {
  std::vector<Eigen::Index> kept;
  for (Eigen::Index i = 0; i < rays.size(); ++i)
    if (keep(i)) kept.push_back(i);
  return {rays.a(Eigen::all, kept), rays.b(Eigen::all, kept)};
}

// Polishes the pose on the RANSAC inliers, then once more on every correspondence within twice
// the threshold of the polished pose: a local optimisation as in LO-RANSAC, which wins back the
// good matches that the paper's tight 0.9 px threshold leaves out.
RelativePose polish(const RelativePose& start, const Rays& all, const std::vector<uchar>& inliers,
                    double threshold) {
  const RelativePose refined = refine_relative_pose(
      start, select(all, [&](Eigen::Index i) { return inliers[i] != 0; }), threshold);
  const Eigen::ArrayXd distances = sampson_distances(essential_matrix(refined), all);
  const Rays near =
      select(all, [&](Eigen::Index i) { return std::abs(distances[i]) < 2 * threshold; });
  return refine_relative_pose(refined, near, threshold);
}

}  // namespace

RobustMethod parse_robust_method(const std::string& name) {
  for (int i = 0; i < 3; ++i) {
    if (name == kMethodNames[i]) return static_cast<RobustMethod>(i);
  }
  throw InputError("--method",
                   "unknown robust method '" + name + "' (known: ransac, magsac, gc-ransac)");
}

std::string to_string(RobustMethod method) { return kMethodNames[static_cast<int>(method)]; }

std::string to_string(PosePath path) { return kPathNames[static_cast<int>(path)]; }

void validate(const PoseOptions& options) {
  if (!(options.prob > 0 && options.prob < 1))
    throw InputError("pose options", "the RANSAC probability must be in (0, 1)");
  if (!(options.threshold_px > 0))
    throw InputError("pose options", "the RANSAC threshold must be positive");
  if (options.max_iterations < 1)
    throw InputError("pose options", "the iteration limit must be positive");
  if (!(options.fixed_translation_m >= 0) || !(options.speed_mps >= 0))
    throw InputError("pose options", "translation magnitude and speed must not be negative");
  if (!(options.no_overlap_axis.norm() > 0) || !(options.no_overlap_heading.norm() > 0))
    throw InputError("pose options", "the no-overlap axis and heading must be non-zero");
}

double translation_magnitude(double dt, const PoseOptions& options) {
  if (options.speed_mps <= 0) return options.fixed_translation_m;
  if (!std::isfinite(dt) || dt < 0)
    throw std::invalid_argument("translation_magnitude: the time interval must be finite and >= 0");
  return options.speed_mps * dt;
}

TwoViewResult estimate_two_view(const std::vector<Match>& matches, const Camera& camera, double dt,
                                const PoseOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  validate(options);
  const double magnitude = translation_magnitude(dt, options);
  TwoViewResult result;
  result.matches = static_cast<int>(matches.size());

  std::vector<cv::Point2d> a, b;
  confident_points(matches, camera, options.min_confidence, a, b);
  result.confident = static_cast<int>(a.size());

  RelativePose pose;
  std::vector<uchar> inliers;
  PureRotationFit rotation;
  if (result.confident >= options.min_confident_matches) {
    const Rays rays = rays_of(a, b, camera);
    rotation = fit_pure_rotation(rays.a, rays.b, options.stationary_tolerance_px / camera.fx);
  }
  if (result.confident < options.min_confident_matches) {
    result.path = PosePath::no_overlap;
  } else if (rotation.inliers >= options.stationary_fraction * result.confident) {
    result.path = PosePath::stationary;
    result.inliers = rotation.inliers;
  } else if (essential_pose(a, b, camera, options, pose, inliers)) {
    result.inliers = static_cast<int>(inliers.size()) -
                     static_cast<int>(std::count(inliers.begin(), inliers.end(), 0));
    if (result.inliers >= options.min_inliers) {
      result.path = PosePath::essential;
      if (options.refine)
        pose = polish(pose, rays_of(a, b, camera), inliers, options.threshold_px / camera.fx);
    }
  }

  if (result.path == PosePath::essential) {
    result.direction = pose.t;
    result.pose.R = pose.R;
    result.pose.t = magnitude * pose.t;
  } else if (result.path == PosePath::stationary) {
    result.pose.R = rotation.R;
  } else {
    result.pose.R = rotation_about(options.no_overlap_axis, options.no_overlap_angle);
    // Camera b's centre c lies ahead of a; t = -R c in the b_from_a convention.
    result.pose.t = -(result.pose.R * (magnitude * options.no_overlap_heading.normalized()));
  }
  result.estimate_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace matchloc
