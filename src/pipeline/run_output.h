#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "io/sequence.h"
#include "io/trajectory_io.h"
#include "matchers/factory.h"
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
  std::string out_dir;
  io::TrajectoryFormat output_format = io::TrajectoryFormat::tum;
  // Also a picture of each pair's matches (pipeline/match_images.h), OUT/matches/<from>-<to>.jpg
  // (matches_<id>/ per sequence when there are several), which report.json's pairs link to.
  bool save_matches = false;
  // A trained refiner's folder (stage2/refine): recorded in config.json; the caller builds its
  // stage and passes it to run_to_folder.
  std::string refiner_model;
  std::string refiner_use = "magnitude";  // stage2/refine's RefinerUse, by name
  bool quiet = false;
  // Told, one line each as soon as known, where each sequence's timestamps and camera came
  // from (an estimated focal length included) and the readers' warnings; the CLI prints them.
  std::function<void(const std::string&)> on_input_note;
};

struct RunSummary {
  std::vector<std::string> written;  // paths of the files written, and of a folder of pictures
  std::vector<std::string> warnings;
  std::size_t pairs = 0;
  std::string metrics_table;  // empty without ground truth
};

// `stages`: run after the heuristics on every pair (run_odometry), e.g. the refiner's.
RunSummary run_to_folder(const RunRequest& request,
                         const std::vector<const PairStage*>& stages = {});

}  // namespace matchloc
