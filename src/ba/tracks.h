// ba: tracks over a window of consecutive frames, chained from the inlier matches of each pair
// through the feature indices they share, and triangulated from every frame that sees them.
// What the bundle adjustment (ba/bundle_adjustment.h) works on.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "core/camera.h"
#include "core/pose.h"
#include "matching/matcher.h"
#include "pose/triangulation.h"

namespace matchloc {

struct TrackObservation {
  std::size_t frame = 0;       // into the window's frames
  Eigen::Vector2d normalised;  // undistorted camera coordinates (z = 1)
};

struct Track {
  std::vector<TrackObservation> observations;       // one per frame, in frame order
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  // world (the first frame's camera)
  bool triangulated = false;
  double max_reprojection_px = 0;  // over its observations, after triangulation
  double parallax_deg = 0;         // the widest angle between two of its observed rays
};

// The inlier matches of one pair of consecutive frames (frames k and k + 1 of the window).
struct PairInliers {
  const std::vector<Match>* matches = nullptr;
  const std::vector<int>* inliers = nullptr;  // indices into *matches; null: none
};

// Tracks from the pairs of frames 0-1, 1-2, ...: a match whose feature in frame k is the
// feature that the pair before matched into frame k extends that track; a match without
// feature indices (dense flow) is a track of its own two frames. A feature matched twice into
// the same frame keeps its first match. Observations in undistorted normalised coordinates.
std::vector<Track> build_tracks(const std::vector<PairInliers>& pairs, const Camera& camera);

// Each track triangulated (linear, over all its observations) with the frames' poses
// (camera_from_world, one per window frame); `triangulated` where the point is in front of
// every camera, reprojects within max_reprojection_px in every frame and has the parallax.
// `focal_px` converts normalised errors to pixels.
void triangulate_tracks(std::vector<Track>& tracks, const std::vector<Pose>& camera_from_world,
                        double focal_px, const TriangulationOptions& options = {});

}  // namespace matchloc
