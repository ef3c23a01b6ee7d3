#include "eval/report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "core/error.h"

namespace matchloc::eval {
namespace {

struct TrajectoryPair {
  const Trajectory* ground_truth;
  const Trajectory* estimate;
};

std::string join_ids(const std::vector<Trajectory>& trajectories) {
  std::string ids;
  for (const Trajectory& trajectory : trajectories) {
    ids += (ids.empty() ? "" : ", ") + (trajectory.id.empty() ? "(no id)" : trajectory.id);
  }
  return ids;
}

std::vector<TrajectoryPair> pair_trajectories(const std::vector<Trajectory>& ground_truth,
                                              const std::vector<Trajectory>& estimate,
                                              std::vector<std::string>& unevaluated_ids) {
  if (ground_truth.empty()) throw InputError("", "the ground truth holds no trajectory");
  if (estimate.empty()) throw InputError("", "the estimate holds no trajectory");
  if (ground_truth.size() == 1 && estimate.size() == 1) {
    return {{&ground_truth.front(), &estimate.front()}};
  }
  std::vector<TrajectoryPair> pairs;
  for (const Trajectory& est : estimate) {
    const auto found = std::find_if(ground_truth.begin(), ground_truth.end(),
                                    [&](const Trajectory& gt) { return gt.id == est.id; });
    if (found == ground_truth.end()) {
      throw InputError("", "the estimated trajectory '" + est.id +
                               "' has no ground truth of that id (ground truth: " +
                               join_ids(ground_truth) + ")");
    }
    pairs.push_back({&*found, &est});
  }
  for (const Trajectory& gt : ground_truth) {
    const bool evaluated = std::any_of(
        pairs.begin(), pairs.end(), [&](const TrajectoryPair& p) { return p.ground_truth == &gt; });
    if (!evaluated) unevaluated_ids.push_back(gt.id);
  }
  return pairs;
}

std::vector<Pose> select(const std::vector<Pose>& poses, const std::vector<std::size_t>& indices) {
  std::vector<Pose> selected;
  selected.reserve(indices.size());
  for (std::size_t index : indices) selected.push_back(poses[index]);
  return selected;
}

std::string trajectory_prefix(const std::string& id) {
  return id.empty() ? std::string() : "trajectory " + id + ": ";
}

std::string delta_label(const RpeOptions& rpe) {
  std::ostringstream text;
  text << rpe.delta << " "
       << (rpe.unit == DeltaUnit::frames ? (rpe.delta == 1 ? "frame" : "frames") : "m");
  if (rpe.all_pairs) text << ", all pairs";
  return text.str();
}

TrajectoryEval evaluate_one(const TrajectoryPair& pair, const EvalOptions& options) {
  const Trajectory& gt = *pair.ground_truth;
  const Trajectory& est = *pair.estimate;
  TrajectoryEval result;
  result.id = est.id.empty() ? gt.id : est.id;
  result.ground_truth_poses = gt.size();
  result.estimate_poses = est.size();
  result.matched_by = resolve_matching(gt, est, options.matching);
  const Association association = match_poses(gt, est, result.matched_by, options.max_time_diff_s);
  result.matched_poses = association.size();
  if (result.matched_poses < 2) {
    throw InputError(
        "", trajectory_prefix(result.id) + "fewer than two poses match, too few for any metric");
  }
  const std::vector<Pose> reference = select(gt.poses, association.reference);
  const std::vector<Pose> estimated = select(est.poses, association.estimate);
  if (result.matched_poses < gt.size()) {
    result.notes.push_back(std::to_string(gt.size() - result.matched_poses) + " of " +
                           std::to_string(gt.size()) + " ground-truth poses have no estimate");
  }

  result.challenge = challenge_errors(reference, estimated);
  for (const Alignment alignment : {Alignment::none, Alignment::se3, Alignment::sim3}) {
    const std::optional<Similarity> similarity = align(reference, estimated, alignment);
    if (!similarity) {
      result.notes.push_back(to_string(alignment) +
                             " alignment impossible: the positions are identical or collinear");
      continue;
    }
    const std::vector<Pose> aligned = similarity->apply(estimated);
    result.ape.push_back(
        {alignment, similarity->scale,
         compute_statistics(ape_errors(reference, aligned, PoseRelation::translation_part)),
         compute_statistics(ape_errors(reference, aligned, PoseRelation::rotation_angle_deg))});
    if (alignment == Alignment::se3) continue;  // a rigid alignment leaves the RPE as it is
    const std::vector<IndexPair> pairs = rpe_pairs(aligned, options.rpe);
    if (pairs.empty()) {
      result.notes.push_back("RPE (" + to_string(alignment) + "): no pair of poses " +
                             delta_label(options.rpe) + " apart");
      continue;
    }
    result.rpe.push_back(
        {alignment, pairs.size(),
         compute_statistics(rpe_errors(reference, aligned, pairs, PoseRelation::translation_part)),
         compute_statistics(
             rpe_errors(reference, aligned, pairs, PoseRelation::rotation_angle_deg))});
  }
  result.rpe_options = options.rpe;
  return result;
}

// A number with at least four significant digits and no exponent in the usual range.
std::string format_value(double value) {
  char buffer[48];
  const double magnitude = std::abs(value);
  if (magnitude == 0) return "0";
  if (magnitude < 1e-3 || magnitude >= 1e12 || !std::isfinite(value)) {
    std::snprintf(buffer, sizeof buffer, "%.3e", value);
  } else {
    const int integer_digits = static_cast<int>(std::floor(std::log10(magnitude))) + 1;
    std::snprintf(buffer, sizeof buffer, "%.*f", std::max(0, 4 - integer_digits), value);
  }
  return buffer;
}

std::string pad(const std::string& text, std::size_t width, bool right_align) {
  if (text.size() >= width) return text;
  const std::string fill(width - text.size(), ' ');
  return right_align ? fill + text : text + fill;
}

constexpr std::size_t kMetricWidth = 22, kAlignmentWidth = 16, kNumberWidth = 11;

void append_stats_row(std::ostringstream& out, const std::string& metric,
                      const std::string& alignment, const ErrorStats& stats) {
  out << "  " << pad(metric, kMetricWidth, false) << pad(alignment, kAlignmentWidth, false);
  for (double value : {stats.rmse, stats.mean, stats.median, stats.std, stats.min, stats.max}) {
    out << pad(format_value(value), kNumberWidth, true);
  }
  out << pad(std::to_string(stats.count), 8, true) << "\n";
}

void append_trajectory(std::ostringstream& out, const TrajectoryEval& t) {
  out << (t.id.empty() ? std::string("Trajectory") : "Trajectory " + t.id) << ": "
      << t.matched_poses << " poses matched by " << to_string(t.matched_by) << " (ground truth "
      << t.ground_truth_poses << ", estimate " << t.estimate_poses << ")\n";
  out << "  Challenge metric:  R_r = " << format_value(t.challenge.rotation_rad)
      << " rad   R_t = " << format_value(t.challenge.translation_m) << " m   over "
      << t.challenge.pairs << " adjacent pairs\n\n";
  out << "  " << pad("metric", kMetricWidth, false) << pad("alignment", kAlignmentWidth, false);
  for (const char* column : {"rmse", "mean", "median", "std", "min", "max"}) {
    out << pad(column, kNumberWidth, true);
  }
  out << pad("n", 8, true) << "\n";
  for (const ApeResult& ape : t.ape) {
    const std::string label = ape.alignment == Alignment::sim3
                                  ? "Sim(3) s=" + format_value(ape.scale)
                                  : to_string(ape.alignment);
    append_stats_row(out, "APE translation [m]", label, ape.translation_m);
  }
  for (const ApeResult& ape : t.ape) {
    if (ape.alignment == Alignment::sim3) continue;  // the same rotations as SE(3)
    const std::string label = ape.alignment == Alignment::se3 ? "SE(3), Sim(3)" : "none";
    append_stats_row(out, "APE rotation [deg]", label, ape.rotation_deg);
  }
  const std::string delta = "delta " + delta_label(t.rpe_options);
  for (const RpeResult& rpe : t.rpe) {
    append_stats_row(out, "RPE translation [m]", to_string(rpe.alignment), rpe.translation_m);
  }
  // An alignment turns every pose alike, so relative rotations only differ where the
  // alignment's scale changes which pairs lie delta metres apart.
  const bool in_frames = t.rpe_options.unit == DeltaUnit::frames;
  for (const RpeResult& rpe : t.rpe) {
    if (in_frames && rpe.alignment != Alignment::none) continue;
    append_stats_row(out, "RPE rotation [deg]", in_frames ? "any" : to_string(rpe.alignment),
                     rpe.rotation_deg);
  }
  if (!t.rpe.empty()) out << "  (RPE over " << delta << ")\n";
  for (const std::string& note : t.notes) out << "  note: " << note << "\n";
}

nlohmann::json stats_json(const ErrorStats& s) {
  return {{"rmse", s.rmse}, {"mean", s.mean}, {"median", s.median}, {"std", s.std},
          {"min", s.min},   {"max", s.max},   {"sse", s.sse},       {"count", s.count}};
}

std::string alignment_key(Alignment alignment) {
  switch (alignment) {
    case Alignment::none:
      return "none";
    case Alignment::se3:
      return "se3";
    case Alignment::sim3:
      return "sim3";
  }
  return "unknown";
}

io::TrajectoryFormat resolved_format(const std::string& path, io::TrajectoryFormat format) {
  return format == io::TrajectoryFormat::automatic ? io::detect_trajectory_format(path) : format;
}

}  // namespace

EvalReport evaluate(const std::vector<Trajectory>& ground_truth,
                    const std::vector<Trajectory>& estimate, const EvalOptions& options) {
  options.rpe.validate();
  EvalReport report;
  for (const TrajectoryPair& pair :
       pair_trajectories(ground_truth, estimate, report.unevaluated_ids)) {
    report.trajectories.push_back(evaluate_one(pair, options));
    report.rotation_rad += report.trajectories.back().challenge.rotation_rad;
    report.translation_m += report.trajectories.back().challenge.translation_m;
  }
  report.rotation_rad /= static_cast<double>(report.trajectories.size());
  report.translation_m /= static_cast<double>(report.trajectories.size());
  return report;
}

EvalReport evaluate_files(const std::string& ground_truth_path, const std::string& estimate_path,
                          const EvalOptions& options) {
  const io::TrajectoryFormat gt_format = resolved_format(ground_truth_path, options.gt_format);
  const io::TrajectoryFormat pred_format = resolved_format(estimate_path, options.pred_format);
  const std::vector<Trajectory> ground_truth = io::read_trajectories(ground_truth_path, gt_format);
  const std::vector<Trajectory> estimate = io::read_trajectories(estimate_path, pred_format);
  EvalOptions resolved = options;
  const bool kitti =
      gt_format == io::TrajectoryFormat::kitti || pred_format == io::TrajectoryFormat::kitti;
  if (resolved.matching == PoseMatching::automatic && kitti) {
    resolved.matching = PoseMatching::by_index;  // a KITTI pose's "timestamp" is its index
  }
  EvalReport report;
  try {
    report = evaluate(ground_truth, estimate, resolved);
  } catch (const InputError& error) {
    throw InputError(estimate_path + " against " + ground_truth_path, error.what());
  }
  report.ground_truth_source = ground_truth_path;
  report.estimate_source = estimate_path;
  return report;
}

std::string format_table(const EvalReport& report) {
  std::ostringstream out;
  if (!report.estimate_source.empty()) {
    out << "Estimate " << report.estimate_source << " against ground truth "
        << report.ground_truth_source << "\n\n";
  }
  for (const TrajectoryEval& trajectory : report.trajectories) {
    append_trajectory(out, trajectory);
    out << "\n";
  }
  if (report.trajectories.size() > 1) {
    out << "Challenge metric, mean over " << report.trajectories.size()
        << " trajectories:  R_r = " << format_value(report.rotation_rad)
        << " rad   R_t = " << format_value(report.translation_m) << " m\n";
  }
  if (!report.unevaluated_ids.empty()) {
    out << "Not evaluated (no estimate): ";
    for (std::size_t i = 0; i < report.unevaluated_ids.size(); ++i) {
      out << (i ? ", " : "") << report.unevaluated_ids[i];
    }
    out << "\n";
  }
  out << "APE/RPE as evo computes them; n = number of errors.\n"
         "A monocular estimate has no scale of its own: for it the Sim(3)-aligned APE is the "
         "meaningful one\n(R_r and rotation errors do not depend on scale; R_t and translations "
         "without Sim(3) do).";
  return out.str();
}

nlohmann::json to_json(const EvalReport& report) {
  nlohmann::json trajectories = nlohmann::json::array();
  for (const TrajectoryEval& t : report.trajectories) {
    nlohmann::json ape = nlohmann::json::object();
    for (const ApeResult& a : t.ape) {
      ape[alignment_key(a.alignment)] = {{"scale", a.scale},
                                         {"translation_m", stats_json(a.translation_m)},
                                         {"rotation_deg", stats_json(a.rotation_deg)}};
    }
    nlohmann::json rpe = {{"delta", t.rpe_options.delta},
                          {"unit", to_string(t.rpe_options.unit)},
                          {"all_pairs", t.rpe_options.all_pairs}};
    for (const RpeResult& r : t.rpe) {
      rpe[alignment_key(r.alignment)] = {{"pairs", r.pairs},
                                         {"translation_m", stats_json(r.translation_m)},
                                         {"rotation_deg", stats_json(r.rotation_deg)}};
    }
    trajectories.push_back({{"id", t.id},
                            {"poses",
                             {{"ground_truth", t.ground_truth_poses},
                              {"estimate", t.estimate_poses},
                              {"matched", t.matched_poses}}},
                            {"matched_by", to_string(t.matched_by)},
                            {"challenge",
                             {{"rotation_rad", t.challenge.rotation_rad},
                              {"translation_m", t.challenge.translation_m},
                              {"pairs", t.challenge.pairs}}},
                            {"ape", ape},
                            {"rpe", rpe},
                            {"notes", t.notes}});
  }
  return {{"ground_truth", report.ground_truth_source},
          {"estimate", report.estimate_source},
          {"challenge",
           {{"rotation_rad", report.rotation_rad},
            {"translation_m", report.translation_m},
            {"trajectories", report.trajectories.size()}}},
          {"trajectories", trajectories},
          {"unevaluated_ground_truth", report.unevaluated_ids}};
}

}  // namespace matchloc::eval
