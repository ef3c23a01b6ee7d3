#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "eval/alignment.h"
#include "eval/association.h"
#include "eval/metrics.h"
#include "eval/statistics.h"
#include "io/trajectory_io.h"

namespace matchloc::eval {

struct EvalOptions {
  io::TrajectoryFormat gt_format = io::TrajectoryFormat::automatic;
  io::TrajectoryFormat pred_format = io::TrajectoryFormat::automatic;
  RpeOptions rpe;  // 1 frame
  // automatic: by name when both files name their poses, by index when either is KITTI,
  // otherwise by timestamp within max_time_diff_s.
  PoseMatching matching = PoseMatching::automatic;
  double max_time_diff_s = 1e-6;
};

struct ApeResult {
  Alignment alignment = Alignment::none;
  double scale = 1;  // of the Sim(3) alignment, 1 for the others
  ErrorStats translation_m, rotation_deg;
};

struct RpeResult {
  Alignment alignment = Alignment::none;
  std::size_t pairs = 0;
  ErrorStats translation_m, rotation_deg;
};

struct TrajectoryEval {
  std::string id;
  std::size_t ground_truth_poses = 0, estimate_poses = 0, matched_poses = 0;
  PoseMatching matched_by = PoseMatching::by_timestamp;
  ChallengeErrors challenge;
  std::vector<ApeResult> ape;  // none, SE(3), Sim(3): those the positions allow
  RpeOptions rpe_options;
  std::vector<RpeResult> rpe;      // none, Sim(3): those with at least one pair
  std::vector<std::string> notes;  // what was left out, and why
};

struct EvalReport {
  std::string ground_truth_source, estimate_source;  // file paths, when read from files
  std::vector<TrajectoryEval> trajectories;
  std::vector<std::string> unevaluated_ids;  // ground-truth trajectories without an estimate
  // The challenge metric: the mean over trajectories of the per-trajectory means.
  double rotation_rad = 0, translation_m = 0;
};

// Pairs trajectories by id (a single trajectory on each side goes together whatever its id),
// matches their poses and computes the challenge metric, APE with no, SE(3) and Sim(3) alignment
// and RPE with no and Sim(3) alignment. Throws InputError when an estimated trajectory or pose
// has no ground truth, or fewer than two poses match.
EvalReport evaluate(const std::vector<Trajectory>& ground_truth,
                    const std::vector<Trajectory>& estimate, const EvalOptions& options);

// Reads both files (errors name the file and line) and evaluates them.
EvalReport evaluate_files(const std::string& ground_truth_path, const std::string& estimate_path,
                          const EvalOptions& options);

// A table for people: aligned columns with units, one block per trajectory, the challenge mean
// and a footnote on which numbers are meaningful for a monocular estimate.
std::string format_table(const EvalReport& report);
nlohmann::json to_json(const EvalReport& report);

}  // namespace matchloc::eval
