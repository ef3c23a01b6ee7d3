#include "pipeline/run_output.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "core/error.h"
#include "eval/plot.h"
#include "eval/report.h"
#include "io/image.h"
#include "pipeline/camera_estimation.h"
#include "pipeline/match_images.h"
#include "pipeline/progress.h"
#include "pipeline/run_config.h"

namespace matchloc {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

double median(std::vector<double> values) {
  if (values.empty()) return 0;
  const std::size_t mid = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + mid, values.end());
  const double upper = values[mid];
  if (values.size() % 2 == 1) return upper;
  return 0.5 * (upper + *std::max_element(values.begin(), values.begin() + mid));
}

// Ground truth at the frames the estimate kept, re-expressed in the first kept camera's frame so
// that it shares the estimate's world (the metrics do not need this; the plot does).
Trajectory ground_truth_at(const io::Sequence& sequence, const OdometryResult& result) {
  Trajectory truth;
  truth.id = result.trajectory.id;
  truth.stamps = result.trajectory.stamps;
  truth.names = result.trajectory.names;
  const Pose first_from_world = (*sequence.ground_truth)[result.frame_index.front()].inverse();
  for (std::size_t i : result.frame_index) {
    truth.poses.push_back(first_from_world * (*sequence.ground_truth)[i]);
  }
  return truth;
}

double total_ms(const PairTimings& t) {
  return t.decode_ms + t.features_ms + t.match_ms + t.estimate_ms + t.stages_ms;
}

// A frame's name as a file name: without its extension, its folders joined by '_'.
std::string file_stem(const std::string& name) {
  std::string stem = fs::path(name).replace_extension().string();
  std::replace(stem.begin(), stem.end(), '/', '_');
  return stem;
}

// Where the picture of a pair's matches lies, relative to OUT: FOLDER/<from>-<to>.jpg.
std::string matches_image(const std::string& folder, const io::Sequence& sequence,
                          const PairReport& pair) {
  return (fs::path(folder) / (file_stem(sequence.frames[pair.from].name) + "-" +
                              file_stem(sequence.frames[pair.to].name) + ".jpg"))
      .string();
}

// `matches_folder`: where the pictures of the matches lie, relative to OUT (empty: none saved).
json bundle_json(const std::optional<BundleAdjustmentSummary>& summary) {
  if (!summary) return nullptr;
  const BundleAdjustmentSummary& b = *summary;
  return {{"points", b.points},
          {"observations", b.observations},
          {"initial_rms_px", b.initial_rms_px},
          {"final_rms_px", b.final_rms_px},
          {"iterations", b.iterations},
          {"usable", b.usable}};
}

json pair_json(const io::Sequence& sequence, const PairReport& pair,
               const std::string& matches_folder) {
  const TwoViewResult& measured = pair.two_view;
  json geometry = nullptr;
  if (measured.geometry) {
    const MeasuredGeometry& g = *measured.geometry;
    geometry = {{"model", to_string(g.model)},
                {"rotation_deg", rotation_angle(g.R) * 180.0 / kPi},
                {"direction", {g.direction.x(), g.direction.y(), g.direction.z()}},
                {"inliers", g.inliers.size()},
                {"cost", g.cost},
                {"seed", g.planar_seed ? "planar" : "five_point"},
                {"turned_forwards", g.turned_forwards}};
  }
  json scale = json::object();
  if (pair.ground) {
    const GroundPlaneFit& g = *pair.ground;
    scale["ground"] = {{"confident", g.confident},
                       {"scale_m", g.scale},
                       {"candidates", g.candidates},
                       {"inliers", g.inliers},
                       {"standard_error", g.standard_error},
                       {"normal", {g.normal.x(), g.normal.y(), g.normal.z()}}};
  }
  if (pair.carried) {
    const CarriedScale& c = *pair.carried;
    scale["carried"] = {{"confident", c.confident},
                        {"ratio", c.ratio},
                        {"points", c.points},
                        {"standard_error", c.standard_error}};
  }
  const json bundle = bundle_json(pair.bundle);
  const Pose& pose = pair.pose.pose;
  return {{"from", sequence.frames[pair.from].name},
          {"to", sequence.frames[pair.to].name},
          {"dt_s", pair.dt},
          {"gap", pair.gap},
          {"path", to_string(pair.pose.path)},
          {"no_overlap_rule", to_string(pair.pose.rule)},
          {"scale_source", to_string(pair.pose.scale_origin)},
          {"scale_evidence", scale},
          {"amended_by", pair.amended_by},
          {"bundle_adjustment", bundle},
          {"matches", measured.matches},
          {"confident_matches", measured.confident},
          {"inliers", measured.estimator_inliers},
          {"measured", geometry},
          {"measurement_failure", to_string(measured.failure)},
          {"rotation_deg", rotation_angle(pose.R) * 180.0 / kPi},
          {"translation_m", pose.t.norm()},
          {"matches_image", matches_folder.empty()
                                ? json(nullptr)
                                : json(matches_image(matches_folder, sequence, pair))},
          {"ms",
           {{"decode", pair.timings.decode_ms},
            {"features", pair.timings.features_ms},
            {"match", pair.timings.match_ms},
            {"estimate", pair.timings.estimate_ms},
            {"stages", pair.timings.stages_ms}}}};
}

json sequence_json(const io::Sequence& sequence, const OdometryResult& result,
                   const std::string& matches_folder) {
  json pairs = json::array();
  std::vector<double> decode, features, match, estimate, total;
  std::map<std::string, int> paths, rules;  // rules: of the pairs nothing measured
  for (const PairReport& pair : result.pairs) {
    pairs.push_back(pair_json(sequence, pair, matches_folder));
    decode.push_back(pair.timings.decode_ms);
    features.push_back(pair.timings.features_ms);
    match.push_back(pair.timings.match_ms);
    estimate.push_back(pair.timings.estimate_ms);
    total.push_back(total_ms(pair.timings));
    ++paths[to_string(pair.pose.path)];
    if (pair.pose.rule != NoOverlapRule::none) ++rules[to_string(pair.pose.rule)];
  }
  const Camera& camera = sequence.camera;
  return {{"id", sequence.id},
          {"source", sequence.source},
          {"timestamps_from", io::to_string(sequence.stamps_from)},
          {"camera_from", io::to_string(sequence.camera_from)},
          {"camera", io::to_string(camera)},
          {"frames", sequence.frames.size()},
          {"frames_used", result.frame_index.size()},
          {"static_fraction", result.static_fraction},
          {"sequence_bundle_adjustment", bundle_json(result.sequence_bundle)},  // --ba full
          {"paths", paths},
          {"no_overlap_rules", rules},
          {"median_ms",
           {{"decode", median(decode)},
            {"features", median(features)},
            {"match", median(match)},
            {"estimate", median(estimate)},
            {"total", median(total)}}},
          {"warnings", result.warnings},
          {"pairs", pairs}};
}

// OUT's name for one sequence's output: `stem` + `extension`, with the sequence's id after the
// stem when the run has several.
std::string per_sequence(const std::string& stem, const std::string& extension,
                         const io::Sequence& sequence, bool several) {
  return several ? stem + "_" + sequence.id + extension : stem + extension;
}

// Where a sequence's match pictures go, relative to OUT; empty without --save-matches.
std::string matches_folder(const RunRequest& request, const io::Sequence& sequence, bool several) {
  return request.save_matches ? per_sequence("matches", "", sequence, several) : std::string();
}

void write_json(const fs::path& path, const json& value) {
  std::ofstream out(path);
  out << value.dump(2) << "\n";
  if (!out) throw InputError(path.string(), "cannot write the file");
}

std::string extension(io::TrajectoryFormat format) {
  return format == io::TrajectoryFormat::aisg ? ".csv" : ".txt";
}

// One file for the challenge CSV (it holds several trajectories); one per trajectory otherwise,
// suffixed with its id when there are several.
std::vector<std::string> write_in_format(const fs::path& dir, const std::string& stem,
                                         const std::vector<Trajectory>& trajectories,
                                         io::TrajectoryFormat format) {
  if (format == io::TrajectoryFormat::aisg || trajectories.size() == 1) {
    const std::string path = (dir / (stem + extension(format))).string();
    io::write_trajectories(path, trajectories, format);
    return {path};
  }
  std::vector<std::string> paths;
  for (const Trajectory& t : trajectories) {
    paths.push_back((dir / (stem + "_" + t.id + extension(format))).string());
    io::write_trajectories(paths.back(), {t}, format);
  }
  return paths;
}

std::vector<std::size_t> gap_indices(const OdometryResult& result) {
  std::vector<std::size_t> gaps;
  for (std::size_t k = 0; k < result.pairs.size(); ++k) {
    if (result.pairs[k].gap) gaps.push_back(k);
  }
  return gaps;
}

// The estimate's poses whose pair took a heuristic: the no-overlap rotation where nothing was
// measured; an assumed length (the constant, a speed) where the run asked for a measured one,
// from the ground or automatic scale source (under const or speed every length is assumed, by
// choice, and a mark on every pose would say nothing). A pair that one of the run's `stages`
// amended has that stage's pose instead and is not marked.
std::vector<eval::PlotMark> heuristic_marks(const OdometryResult& result, ScaleSource source,
                                            const std::vector<const PairStage*>& stages) {
  std::set<std::string> later;
  for (const PairStage* stage : stages) later.insert(stage->name());
  const bool measured_scale = source == ScaleSource::ground || source == ScaleSource::automatic;
  std::vector<eval::PlotMark> marks;
  for (std::size_t k = 0; k < result.pairs.size(); ++k) {
    const PairReport& pair = result.pairs[k];
    if (std::any_of(pair.amended_by.begin(), pair.amended_by.end(),
                    [&](const std::string& stage) { return later.count(stage) > 0; }))
      continue;
    const ScaleOrigin origin = pair.pose.scale_origin;
    const std::size_t end = k + 1;  // pair k joins the estimate's poses k and k + 1
    if (pair.pose.path == PosePath::no_overlap || pair.pose.path == PosePath::degenerate) {
      marks.push_back({end, eval::PlotMarkKind::rotation_heuristic});
    } else if (measured_scale && pair.pose.path == PosePath::essential &&
               (origin == ScaleOrigin::constant || origin == ScaleOrigin::speed ||
                origin == ScaleOrigin::recent_speed || origin == ScaleOrigin::sequence_speed)) {
      marks.push_back({end, eval::PlotMarkKind::assumed_length});
    }
  }
  return marks;
}

// Estimates the focal length where the input gives none, with features under the run's mask
// (kept in `start` for stage 1), and says where the timestamps and the camera came from (with
// the reader's warnings).
std::vector<std::string> resolve_inputs(io::Sequence& sequence, const Matcher& matcher,
                                        const CameraEstimationOptions& options,
                                        const MaskOptions& mask,
                                        std::optional<SequenceStart>& start) {
  std::vector<std::string> lines;
  const std::string who = sequence.source + ": ";
  static const char* const kHow[] = {"", "frame k at k / F s", "the numbers in the file names",
                                     "EXIF DateTimeOriginal + SubSecTimeOriginal",
                                     "the video's presentation times"};  // StampSource order
  if (sequence.stamps_from != io::StampSource::listed)
    lines.push_back(who + "timestamps from " + io::to_string(sequence.stamps_from) + " (" +
                    kHow[static_cast<int>(sequence.stamps_from)] + ")");
  for (const std::string& warning : sequence.warnings) lines.push_back("warning: " + warning);
  if (sequence.camera_from == io::CameraSource::unknown) {
    start = start_sequence(sequence, {sequence.camera.width, sequence.camera.height}, mask);
    CameraEstimate estimate = estimate_camera(sequence, matcher, options, start->mask);
    start->prepared = std::move(estimate.prepared);
    lines.push_back((estimate.poorly_determined ? "warning: " : "") + who + estimate.line);
  } else if (sequence.camera_from != io::CameraSource::file)
    lines.push_back(who + "camera from " + io::to_string(sequence.camera_from) + ": " +
                    io::to_string(sequence.camera));
  return lines;
}

}  // namespace

void create_out_dir(const std::string& out_dir) {
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) throw InputError(out_dir, "cannot create the output folder: " + ec.message());
}

std::function<void(const WindowFrame&, const WindowFrame&, const WindowPair&)> match_drawer(
    const RunRequest& request, const io::Sequence& sequence, bool several) {
  const std::string folder = matches_folder(request, sequence, several);
  if (folder.empty()) return {};
  const fs::path dir(request.out_dir);
  create_out_dir((dir / folder).string());
  return [dir, folder, &sequence](const WindowFrame& from, const WindowFrame& to,
                                  const WindowPair& pair) {
    io::write_image((dir / matches_image(folder, sequence, pair.report)).string(),
                    draw_pair_matches(from.gray, to.gray, pair.matches, pair.report.two_view));
  };
}

RunSummary run_to_folder(const RunRequest& request, const std::vector<const PairStage*>& stages) {
  io::ReadOptions read = request.read;
  read.allow_unknown_focal = true;  // estimated below, with the run's matcher
  std::vector<io::Sequence> sequences = io::read_sequences(request.input, read);
  create_out_dir(request.out_dir);  // before the work, so that a wrong path fails at once

  const std::unique_ptr<Matcher> matcher = make_matcher(request.matcher, request.matcher_options);
  // Per sequence: its mask and first features where the camera's estimation needed them.
  std::vector<std::optional<SequenceStart>> starts(sequences.size());
  for (std::size_t i = 0; i < sequences.size(); ++i) {
    for (const std::string& line : resolve_inputs(sequences[i], *matcher, request.camera_estimation,
                                                  request.odometry.mask, starts[i])) {
      if (request.on_input_note) request.on_input_note(line);
    }
  }
  std::vector<OdometryResult> results;
  for (std::size_t i = 0; i < sequences.size(); ++i) {
    const io::Sequence& sequence = sequences[i];
    Progress progress("pairs" + (sequences.size() > 1 ? " " + sequence.id : std::string()),
                      sequence.frames.size() - 1, !request.quiet);
    OdometryOptions options = request.odometry;
    options.on_progress = [&progress](std::size_t done, std::size_t) { progress.update(done); };
    options.on_pair_measured = match_drawer(request, sequence, sequences.size() > 1);
    results.push_back(run_odometry(sequence, *matcher, options, stages, std::move(starts[i])));
    progress.finish();
  }
  return write_run_folder(request, sequences, results, matcher->weights_file(), stages);
}

RunSummary write_run_folder(const RunRequest& request, const std::vector<io::Sequence>& sequences,
                            const std::vector<OdometryResult>& results,
                            const std::string& weights_file,
                            const std::vector<const PairStage*>& stages) {
  create_out_dir(request.out_dir);
  const fs::path dir(request.out_dir);
  const bool several = sequences.size() > 1;
  RunSummary summary;
  for (const io::Sequence& sequence : sequences) {
    const std::string name = per_sequence("camera", ".json", sequence, several);
    io::write_camera_json((dir / name).string(), sequence.camera);
    summary.written.push_back((dir / name).string());
  }
  const json config = run_config_json(request, weights_file);
  write_json(dir / "config.json", config);
  summary.written.push_back((dir / "config.json").string());
  std::vector<Trajectory> estimates, truths;
  json report = {{"input", request.input}, {"config", config}};
  for (std::size_t s = 0; s < sequences.size(); ++s) {
    const io::Sequence& sequence = sequences[s];
    const OdometryResult& result = results[s];
    const std::string matches = matches_folder(request, sequence, several);
    if (!matches.empty()) summary.written.push_back((dir / matches).string() + "/");
    summary.pairs += result.pairs.size();
    summary.warnings.insert(summary.warnings.end(), result.warnings.begin(), result.warnings.end());
    report["sequences"].push_back(sequence_json(sequence, result, matches));
    estimates.push_back(result.trajectory);
    const bool has_truth = sequence.ground_truth.has_value();
    if (has_truth) truths.push_back(ground_truth_at(sequence, result));
    const std::string plot_name = per_sequence("trajectory", ".png", sequence, several);
    eval::PlotOptions plot;
    plot.title =
        "matchloc " + request.matcher + ": " + (sequence.id.empty() ? request.input : sequence.id);
    plot.marks = heuristic_marks(result, request.odometry.heuristics.scale_source, stages);
    eval::write_trajectory_plot((dir / plot_name).string(), result.trajectory,
                                has_truth ? &truths.back() : nullptr, gap_indices(result), plot);
    summary.written.push_back((dir / plot_name).string());
  }

  for (const std::string& path :
       write_in_format(dir, "trajectory", estimates, request.output_format)) {
    summary.written.push_back(path);
  }
  if (!truths.empty() && truths.size() == estimates.size()) {
    for (const std::string& path :
         write_in_format(dir, "groundtruth", truths, request.output_format)) {
      summary.written.push_back(path);
    }
    const eval::EvalReport metrics = eval::evaluate(truths, estimates, eval::EvalOptions{});
    summary.metrics = eval::to_json(metrics);
    write_json(dir / "metrics.json", summary.metrics);
    summary.written.push_back((dir / "metrics.json").string());
    summary.metrics_table = eval::format_table(metrics);
  }
  write_json(dir / "report.json", report);
  summary.written.push_back((dir / "report.json").string());
  summary.estimates = std::move(estimates);
  return summary;
}

}  // namespace matchloc
