#pragma once

#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "io/sequence.h"
#include "io/trajectory_io.h"
#include "matchers/factory.h"
#include "pipeline/camera_estimation.h"
#include "pipeline/odometry.h"

namespace matchloc {

// What `matchloc run` does, as a library call: read the input, build the matcher once, run
// stage 1 on every sequence in it and write OUT/ = trajectory (chosen format), report.json,
// config.json (everything needed to repeat the run: run_config.h), a plot per sequence, the
// camera the run used (camera.json, or camera_<id>.json per sequence when there are several;
// estimated when the input gives no focal length: pipeline/camera_estimation.h), each pair's
// matches where asked (save_matches) and, when the input has ground truth, groundtruth.* in the
// same format and metrics.json.
struct RunRequest {
  std::string input;
  io::ReadOptions read;
  std::string matcher = "sift";
  MatcherOptions matcher_options;
  OdometryOptions odometry;
  // The focal length's, where the input gives none (pipeline/camera_estimation.h).
  CameraEstimationOptions camera_estimation;
  std::string out_dir;
  io::TrajectoryFormat output_format = io::TrajectoryFormat::tum;
  // Also a picture of each pair's matches (pipeline/match_images.h), OUT/matches/<from>-<to>.jpg
  // (matches_<id>/ per sequence when there are several), which report.json's pairs link to.
  bool save_matches = false;
  // A trained refiner's folder (stage2/refine): recorded in config.json; the caller builds its
  // stage and passes it to run_to_folder.
  std::string refiner_model;
  std::string refiner_use = "length";  // stage2/refine's RefinerUse, by name
  bool quiet = false;
  // Told, one line each as soon as known, where each sequence's timestamps and camera came
  // from (an estimated focal length included) and the readers' warnings; the CLI prints them.
  std::function<void(const std::string&)> on_input_note;
};

struct RunSummary {
  std::vector<std::string> written;  // paths of the files written, and of a folder of pictures
  std::vector<std::string> warnings;
  std::size_t pairs = 0;
  std::vector<Trajectory> estimates;  // one per sequence, as written
  nlohmann::json metrics;             // as metrics.json; null without ground truth
  std::string metrics_table;          // empty without ground truth
};

// `stages`: run after the heuristics on every pair (run_odometry), e.g. the refiner's.
RunSummary run_to_folder(const RunRequest& request,
                         const std::vector<const PairStage*>& stages = {});

// What run_to_folder writes, for sequences already run (one result each, in order): also
// for frames that came one at a time (pipeline/live_run.h). `weights_file`: the matcher's, for
// config.json; `stages`: those the run had after the heuristics (the plot does not mark a pair
// that one of them amended). InputError naming a file that cannot be written.
RunSummary write_run_folder(const RunRequest& request, const std::vector<io::Sequence>& sequences,
                            const std::vector<OdometryResult>& results,
                            const std::string& weights_file,
                            const std::vector<const PairStage*>& stages = {});
// With request.save_matches, what OdometryOptions::on_pair_measured does for `sequence`: draws
// each pair's matches into OUT/matches/ (matches_<id>/ when there are `several` sequences),
// creating it; empty without. `sequence` must outlive it (its frames name the pictures).
std::function<void(const WindowFrame&, const WindowFrame&, const WindowPair&)> match_drawer(
    const RunRequest& request, const io::Sequence& sequence, bool several);
// Creates OUT/ (and its parents); InputError naming it when that fails.
void create_out_dir(const std::string& out_dir);

}  // namespace matchloc
