// pose: relative poses of a camera on a vehicle that drives on a plane: a rotation about the
// road's normal and a translation parallel to the road, two degrees of freedom where the
// essential matrix has five. On a turn the five-point estimate can trade rotation for sideways
// translation (demo seed 1: 28.5 degrees measured on a 40.6 degree turn, with as many inliers
// as the truth); the planar fit cannot, and it seeds the general polish (two_view.h).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>

#include "pose/relative_pose_polish.h"

namespace matchloc {

struct PlanarMotionFit {
  RelativePose pose;  // t up to its sign: the caller decides it by cheirality
  int inliers = 0;    // within the threshold (Sampson distance)
};

// The planar motion that most of the correspondences fit within `threshold` (normalised units),
// `down` being the road's normal in the camera (CameraMount::down): a linear three-point RANSAC
// over `iterations` samples drawn with `seed`, refitted on its inliers. Empty when there are
// fewer than three correspondences or no sample gives a motion.
std::optional<PlanarMotionFit> fit_planar_motion(const Rays& rays, const Eigen::Vector3d& down,
                                                 double threshold, int iterations,
                                                 std::uint32_t seed = 0);

// How far a pose is from a vehicle's circular motion (radians): the angle between camera b's
// centre, seen from a, and `heading` (the vehicle's forward direction in camera a, flattened
// onto the road) turned about `down` by half the yaw, where a car that turns by an angle moves
// along its chord, in either direction (a car may reverse, and the sign of t is the weakest
// part of a far-seeing pair's measurement): at most pi / 2. Zero for straight driving and for
// exact circular motion.
double circular_motion_deviation(const RelativePose& pose, const Eigen::Vector3d& down,
                                 const Eigen::Vector3d& heading);

// The cosine of the angle between camera b's centre, seen from a, and that chord, forwards:
// negative where the pose moves the car backwards. Zero where the pose does not move it.
double chord_cosine(const RelativePose& pose, const Eigen::Vector3d& down,
                    const Eigen::Vector3d& heading);

}  // namespace matchloc
