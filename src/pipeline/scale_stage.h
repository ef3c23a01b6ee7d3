// pipeline: the metric scale of each pair, as the stage right after the heuristics. Under the
// ground scale source, a measured pair takes its translation's length from the road under a
// camera of known height (ba/ground_plane.h). Under automatic, the lengths of the pairs in the
// window are solved together (ba/scale_chain.h) from the ground planes they see confidently and
// the ratios that the points shared by consecutive pairs give (ba/carried_scale.h), the oldest
// pair's earlier estimate held as a prior; a new pair that no ground plane reaches takes the
// previous pair's metric speed times its interval (not over a gap longer than
// ScaleOptions::max_assumed_gap_s). Everything else keeps the heuristics' fallback.
#pragma once

#include <optional>

#include "ba/carried_scale.h"
#include "ba/ground_plane.h"
#include "ba/scale_chain.h"
#include "pipeline/window.h"

namespace matchloc {

struct ScaleOptions {
  GroundPlaneOptions ground;
  CarriedScaleOptions carried;
  ScaleChainOptions chain;
  // The smallest relative sigma each measurement is given in the chain: a plane's standard error
  // leaves out how far its normal may be off; the ratios' leaves out correlated depth errors.
  double ground_sigma = 0.10, carried_sigma = 0.01;
  double weak_ratio_sigma = 0.15;   // a ratio from fewer shared points than carried.min_points
  double weak_ground_sigma = 0.35;  // a weak plane (GroundPlaneFit::weak), whole sequence only
  double assumed_sigma = 0.3;       // a constant speed assumed between two pairs; a recent speed
  double prior_sigma = 0.05;        // of the oldest pair's earlier estimate, where measured
  // The largest factor by which the speed may change from one pair to the next: a measured
  // ratio beyond it is dropped (the intervals' ratio is assumed instead).
  double max_speed_change = 3.0;
  // After the whole sequence, its lengths solved again all at once (run_odometry), so that a
  // ground plane seen late also corrects pairs that left the window before it.
  bool whole_sequence = true;
  // There, a measured gap pair no ground plane reaches, at most this long, takes the sequence's
  // median speed times its interval (no ratio ties it to its neighbours), as in the window it
  // takes the recent speed: a car unseen for a few seconds most likely kept going. Longer gaps
  // keep the fallback, in the window too: on synthetic seeds 1000-1004
  // and demos 1-5 every measured gap up to 20 s came closer (demo seed 1's 10.8 s: 10 -> 101 m,
  // truth 132), while of those of 27-45 s three were 1.8-4.4 times too long (the car slowed).
  double max_assumed_gap_s = 20;
  // The sequence's median speed, where a pair that is no gap takes it, is held to what a
  // vehicle turning at the pair's measured rate drives: v <= a / omega, at this lateral
  // acceleration (m/s^2; about 0.45 g, the top of everyday driving). The median is a straight
  // road's speed: demo seed 1's turns of 40-56 degrees a second came out twice their length.
  double max_lateral_acceleration = 4.5;
  std::size_t window_frames = 8;  // the window the automatic source solves over, at least 3
  void validate() const;
};

class ScaleStage final : public PairStage {
 public:
  // `source` is ScaleSource::ground or automatic; the mount is the camera's (its height and the
  // road's normal). Throws InputError for invalid options.
  ScaleStage(ScaleSource source, const CameraMount& mount, const ScaleOptions& options);
  std::string name() const override { return "scale"; }
  void process(FrameWindow& window, const Camera& camera) const override;

 private:
  ScaleSource source_;
  CameraMount mount_;
  ScaleOptions options_;
  // The directions of travel of the sequence's measured pairs so far, which level the road's
  // normal (GroundPlaneOptions::normal_from_travel): the mount is rigid, so each tells of the same
  // normal, and all of them average its noise down (on KITTI 07, R_t 0.305 m against 0.344 over
  // the window's alone). A stage serves one sequence, as the stream that makes it.
  mutable std::vector<Eigen::Vector3d> travel_;
};

// The lengths of all of a sequence's pairs solved from the evidence the scale stage left on them
// (ScaleOptions::whole_sequence), with the weak planes (weak_ground_sigma) of the runs that a
// confident plane reaches. Runs that no confident plane reaches take the sequence's median
// metric speed (no faster than their turns allow) and their own weak planes, shaped by their
// ratios; so do the poses the heuristics assumed between frames no gap apart. Pairs nothing
// reaches keep their lengths.
void solve_sequence_scales(std::vector<PairReport>& pairs, const ScaleOptions& options);

}  // namespace matchloc
