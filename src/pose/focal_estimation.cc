// Focal length by scanning the field of view and refining with a golden-section search.
#include "pose/focal_estimation.h"

#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/core/utility.hpp>
#include <tuple>
#include <utility>

#include "core/error.h"
#include "pose/relative_pose_polish.h"

namespace matchloc {
namespace {

constexpr double kDegrees = 180.0 / 3.14159265358979323846;

// The inliers of one pair's fundamental matrix: independent of the focal length, so that
// every focal length is scored on the same points.
struct PairPoints {
  std::vector<cv::Point2d> a, b;
};

std::optional<PairPoints> fundamental_inliers(const std::vector<Match>& matches,
                                              const FocalEstimationOptions& options) {
  PairPoints points;
  for (const Match& m : matches) {
    if (m.confidence < options.min_confidence) continue;
    points.a.emplace_back(m.a.x, m.a.y);
    points.b.emplace_back(m.b.x, m.b.y);
  }
  if (static_cast<int>(points.a.size()) < options.min_inliers) return std::nullopt;
  std::vector<uchar> mask;
  const cv::Mat F =
      cv::findFundamentalMat(points.a, points.b, cv::FM_RANSAC, options.threshold_px, 0.999, mask);
  if (F.empty()) return std::nullopt;
  PairPoints inliers;
  for (std::size_t i = 0; i < mask.size(); ++i) {
    if (!mask[i]) continue;
    inliers.a.push_back(points.a[i]);
    inliers.b.push_back(points.b[i]);
  }
  if (static_cast<int>(inliers.a.size()) < options.min_inliers) return std::nullopt;
  return inliers;
}

struct Intrinsics {
  double f, cx, cy;
};

Rays rays_of(const PairPoints& points, const Intrinsics& k) {
  Rays rays{Eigen::Matrix3Xd(3, points.a.size()), Eigen::Matrix3Xd(3, points.b.size())};
  for (std::size_t i = 0; i < points.a.size(); ++i) {
    const auto col = static_cast<Eigen::Index>(i);
    rays.a.col(col) << (points.a[i].x - k.cx) / k.f, (points.a[i].y - k.cy) / k.f, 1.0;
    rays.b.col(col) << (points.b[i].x - k.cx) / k.f, (points.b[i].y - k.cy) / k.f, 1.0;
  }
  return rays;
}

// The essential matrix RANSAC finds at focal length k.f, as a pose; none when it finds none.
// At a wrong focal length few points fit any essential matrix and RANSAC would run to its
// iteration limit: capped, as the scan also starts from its previous step's pose.
std::optional<RelativePose> ransac_pose(const PairPoints& points, const Intrinsics& k,
                                        double threshold_px) {
  constexpr int kMaxIterations = 100;
  const cv::Matx33d K(k.f, 0, k.cx, 0, k.f, k.cy, 0, 0, 1);
  cv::Mat mask;
  const cv::Mat E = cv::findEssentialMat(points.a, points.b, K, cv::RANSAC, 0.999, threshold_px,
                                         kMaxIterations, mask);
  if (E.rows < 3) return std::nullopt;
  cv::Mat R, t;
  cv::recoverPose(E.rowRange(0, 3), points.a, points.b, K, R, t, mask);
  RelativePose pose;
  cv::cv2eigen(R, pose.R);
  cv::cv2eigen(t, pose.t);
  if (!pose.R.allFinite() || !pose.t.allFinite()) return std::nullopt;
  return pose;
}

// The minimum of `cost` over [lo, hi] (unimodal there) to a relative width `tolerance`, and
// its cost.
template <typename Cost>
std::pair<double, double> golden_section(const Cost& cost, double lo, double hi, double tolerance) {
  const double ratio = (std::sqrt(5.0) - 1) / 2;
  double x1 = hi - ratio * (hi - lo), x2 = lo + ratio * (hi - lo);
  double c1 = cost(x1), c2 = cost(x2);
  while (hi - lo > tolerance * std::abs(lo)) {
    if (c1 < c2) {
      hi = x2, x2 = x1, c2 = c1;
      x1 = hi - ratio * (hi - lo), c1 = cost(x1);
    } else {
      lo = x1, x1 = x2, c1 = c2;
      x2 = lo + ratio * (hi - lo), c2 = cost(x2);
    }
  }
  const double x = (lo + hi) / 2;
  return {x, cost(x)};
}

struct Fit {
  RelativePose pose;
  double cost = 0;
};

// The pose polished from `start` at focal length k.f and its mean Cauchy cost of the pixel
// Sampson errors: in pixels so that focal lengths compare (normalised errors shrink as f grows).
Fit fit_at(const PairPoints& points, const Intrinsics& k, const RelativePose& start,
           double threshold_px) {
  const Rays rays = rays_of(points, k);
  Fit fit;
  fit.pose = polish_relative_pose(start, rays, threshold_px / k.f);
  const Eigen::ArrayXd pixels = sampson_distances(essential_matrix(fit.pose), rays) * k.f;
  fit.cost = (pixels / threshold_px).square().log1p().mean();
  return fit;
}

// Calls work(i) for every pair i < count on OpenCV's worker threads (the count the caller
// fixed: matchers/factory.h), one pair a task.
template <typename Work>
void for_each_pair(std::size_t count, const Work& work) {
  cv::parallel_for_(cv::Range(0, static_cast<int>(count)), [&](const cv::Range& range) {
    for (int i = range.start; i < range.end; ++i) work(static_cast<std::size_t>(i));
  });
}

}  // namespace

void FocalEstimationOptions::validate() const {
  if (!(min_fov_deg > 0 && min_fov_deg < max_fov_deg && max_fov_deg < 180))
    throw InputError("focal.fov_deg", "needs 0 < min < max < 180");
  if (scan_steps < 3) throw InputError("focal.scan_steps", "must be at least 3");
  if (!(threshold_px > 0)) throw InputError("focal.threshold_px", "must be positive");
  if (min_inliers < 8) throw InputError("focal.min_inliers", "must be at least 8");
  if (!(principal_point_range >= 0 && principal_point_range < 0.5))
    throw InputError("focal.principal_point_range", "must lie in [0, 0.5)");
  if (!(tolerance > 0 && tolerance < 0.5))
    throw InputError("focal.tolerance", "must lie in (0, 0.5)");
}

std::optional<FocalEstimate> estimate_focal_length(const std::vector<std::vector<Match>>& pairs,
                                                   int width, int height,
                                                   const FocalEstimationOptions& options) {
  options.validate();
  std::vector<PairPoints> points;
  for (const std::vector<Match>& matches : pairs) {
    if (auto inliers = fundamental_inliers(matches, options)) points.push_back(std::move(*inliers));
  }
  if (points.empty()) return std::nullopt;
  const double cx = (width - 1) / 2.0, cy = (height - 1) / 2.0;
  const auto focal_of_fov = [&](double fov_deg) {
    return width / 2.0 / std::tan(fov_deg / kDegrees / 2);
  };

  // The scan, evenly in log f. Each pair polishes from RANSAC's pose and from its pose at the
  // previous step and keeps the better: RANSAC escapes a wrong basin, the previous step keeps
  // the scan continuous. The pairs are independent: each scans on OpenCV's worker threads.
  const double log_low = std::log(focal_of_fov(options.max_fov_deg));
  const double log_high = std::log(focal_of_fov(options.min_fov_deg));
  std::vector<double> focal(options.scan_steps), cost(options.scan_steps, 0.0);
  for (int s = 0; s < options.scan_steps; ++s)
    focal[s] = std::exp(log_low + (log_high - log_low) * s / (options.scan_steps - 1));
  std::vector<std::vector<Fit>> fits(points.size());  // fits[pair][step]
  for_each_pair(points.size(), [&](std::size_t i) {
    for (int s = 0; s < options.scan_steps; ++s) {
      const Intrinsics k{focal[s], cx, cy};
      Fit fit;
      fit.cost = std::numeric_limits<double>::infinity();
      if (const auto start = ransac_pose(points[i], k, options.threshold_px))
        fit = fit_at(points[i], k, *start, options.threshold_px);
      if (s > 0) {
        const Fit continued = fit_at(points[i], k, fits[i][s - 1].pose, options.threshold_px);
        if (continued.cost < fit.cost) fit = continued;
      }
      if (!std::isfinite(fit.cost))
        fit = fit_at(points[i], k, RelativePose{}, options.threshold_px);
      fits[i].push_back(fit);
    }
  });
  for (int s = 0; s < options.scan_steps; ++s)
    for (const std::vector<Fit>& pair : fits) cost[s] += pair[s].cost / points.size();
  const int best = static_cast<int>(std::min_element(cost.begin(), cost.end()) - cost.begin());

  // Golden-section search between the best step's neighbours, every pair starting from the best
  // step's poses so that the cost changes smoothly with f. Summed in the pairs' order, so that
  // the estimate does not depend on the threads.
  const auto total = [&](const Intrinsics& k) {
    std::vector<double> pair_cost(points.size());
    for_each_pair(points.size(), [&](std::size_t i) {
      pair_cost[i] = fit_at(points[i], k, fits[i][best].pose, options.threshold_px).cost;
    });
    double sum = 0;
    for (const double c : pair_cost) sum += c;
    return sum / points.size();
  };
  const auto focal_cost = [&](double f) { return total({f, cx, cy}); };
  FocalEstimate estimate;
  std::tie(estimate.focal_px, estimate.cost) =
      golden_section(focal_cost, focal[std::max(best - 1, 0)],
                     focal[std::min(best + 1, options.scan_steps - 1)], options.tolerance);
  if (cost[best] < estimate.cost) {  // the refinement's start was worse than the scan's step
    estimate.focal_px = focal[best];
    estimate.cost = cost[best];
  }
  estimate.cx = cx;
  estimate.cy = cy;

  // The principal point, one coordinate after the other, the focal length refined again at
  // every point tried: turning pairs carry it too, and where it is off the image centre (KITTI's
  // by 10 px) assuming the centre biases the focal length (KITTI: by 3 %).
  if (options.principal_point_range > 0) {
    constexpr double kFocalBracket = 1.1;  // the focal length moves little with the point
    const auto refit = [&](double px, double py) {
      return golden_section(
          [&](double f) {
            return total({f, px, py});
          },
          estimate.focal_px / kFocalBracket, estimate.focal_px * kFocalBracket, options.tolerance);
    };
    for (const bool along_x : {true, false}) {
      const double centre = along_x ? cx : cy;
      const double half = options.principal_point_range * (along_x ? width : height);
      const auto point_cost = [&](double c) {
        return (along_x ? refit(c, estimate.cy) : refit(estimate.cx, c)).second;
      };
      const auto [c, point_cost_at] =
          golden_section(point_cost, centre - half, centre + half, options.tolerance);
      if (point_cost_at < estimate.cost) {
        (along_x ? estimate.cx : estimate.cy) = c;
        std::tie(estimate.focal_px, estimate.cost) = refit(estimate.cx, estimate.cy);
      }
    }
  }
  estimate.fov_deg = 2 * std::atan(width / 2.0 / estimate.focal_px) * kDegrees;
  estimate.pairs_used = points.size();
  estimate.contrast = *std::max_element(cost.begin(), cost.end()) / std::max(cost[best], 1e-12);
  estimate.at_bound = best == 0 || best == options.scan_steps - 1;
  return estimate;
}

}  // namespace matchloc
