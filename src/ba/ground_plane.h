// ba: metric scale from the road. A camera at a known height above a road that it sees turns
// the triangulated road points of a pair (unit baseline) into metres: the road plane's distance
// from camera a's centre is d baseline units, so the baseline is height / d metres.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "core/camera.h"
#include "matching/matcher.h"
#include "pose/triangulation.h"
#include "pose/two_view.h"

namespace matchloc {

struct GroundPlaneOptions {
  // Rays at least this far below the horizon (the plane through the camera centre normal to
  // the mount's `down`) are road candidates.
  double min_depression_deg = 2.0;
  // Fit the plane's normal too (within max_normal_deviation_deg of the mount's `down`), or hold
  // it at `down` and fit the distance alone. On KITTI 07 at 1 Hz the free normal tilts towards
  // the far points, whose depths are the least certain, and the scale comes out 16 % short
  // (median); held, it is 4-6 % long.
  bool fit_normal = false;
  double max_normal_deviation_deg = 5.0;
  // Before a held normal is used, turn `down` the least that makes it perpendicular to the
  // directions of travel of the sequence's measured pairs so far (level_with_travel): a vehicle
  // drives on its road. The road's normal is the least known part of a mount, and the scale
  // depends on it steeply: on KITTI 07 at 1 Hz, +y tilted 1 degree towards the front gives R_t
  // 0.36 m and +y itself 0.69 m; the directions of travel put it 0.8-1.0 degrees there.
  bool normal_from_travel = true;
  double inlier_tolerance = 0.05;  // |height - d| / d for a point on the plane
  int min_inliers = 8;
  // A plane with more candidates below it than this share of its inliers is not the road.
  double max_below_fraction = 0.2;
  double max_standard_error = 0.03;  // of d, relative: larger and the fit is not confident
  // A plane that passes every check of the road but the two above, with at least this many
  // inliers, is a weak one: a length to fall back on where no confident plane reaches.
  int weak_min_inliers = 4;
  int iterations = 300;  // RANSAC over one- or three-point planes, fixed seed
  TriangulationOptions triangulation{2.0, 1.0};
  void validate() const;
};

struct GroundPlaneFit {
  double scale = 0;     // metres per baseline unit: mount height / distance
  double distance = 0;  // the plane's distance from camera a's centre, baseline units
  Eigen::Vector3d normal = Eigen::Vector3d::UnitY();  // camera a, pointing to the road
  int candidates = 0;                                 // triangulated inliers below the horizon
  int inliers = 0;                                    // on the plane
  double standard_error = 0;                          // of the distance, relative to it
  bool confident = false;  // enough inliers and standard_error within the bound
  bool weak = false;       // not confident, but weak_min_inliers on a plausible road
};

// The direction of travel of a measured pair: camera b's centre in camera a, unit (zero when
// stationary).
Eigen::Vector3d travel_direction(const MeasuredGeometry& geometry);

// `down` turned about the lateral axis (across the mean direction of travel) until it is
// perpendicular to the median direction of travel (either sign: reversing is travel too); the
// roll stays the mount's. `down` itself for fewer than three directions, a tilt within twice
// its standard error, or one beyond max_deviation_deg (the camera is not on a vehicle: a
// handheld one).
Eigen::Vector3d level_with_travel(const std::vector<Eigen::Vector3d>& travel,
                                  const Eigen::Vector3d& down, double max_deviation_deg);

// The road plane of a measured pair, fitted by RANSAC over the triangulated inliers below the
// horizon (the normal held at or near `mount.down`), with no more than a share of them below it,
// then refitted on its inliers.
// Nothing when the geometry is not an essential one or fewer than three candidates exist.
// Throws InputError for options out of range or a mount without a positive height.
std::optional<GroundPlaneFit> fit_ground_plane(const std::vector<Match>& matches,
                                               const MeasuredGeometry& geometry,
                                               const Camera& camera, const CameraMount& mount,
                                               const GroundPlaneOptions& options = {});

}  // namespace matchloc
