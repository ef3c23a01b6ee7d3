// cli: the `matchloc` executable. Each subcommand maps its flags onto a library call and has no
// logic of its own.
#pragma once

#include <CLI/CLI.hpp>

#include "pipeline/run_output.h"
#include "stage2/inputs/cache.h"

namespace matchloc::synth {
struct SynthOptions;
}

namespace matchloc::cli {

void add_run_command(CLI::App& app);
void add_eval_command(CLI::App& app);
void add_synth_command(CLI::App& app);
void add_calibrate_command(CLI::App& app);
void add_demo_command(CLI::App& app);
void add_features_command(CLI::App& app);
void add_train_command(CLI::App& app);

// Flags shared by `run` and `demo` (matcher, pose estimation, heuristics, output), bound to
// `request`; parse_run_flags() turns the string-valued ones into the request's types.
struct RunFlags {
  std::string format = "auto";
  std::string output_format = "tum";
  std::string method = "ransac";
  std::string no_overlap_axis = "y";
  std::string no_overlap_rule = "evidence";
  std::string scale_source = "auto";
  std::string bundle_mode = bundle_adjustment_available() ? "window" : "off";
  bool paper = false;  // --paper: the paper's stage 1
  double camera_height = 0;
  std::string frames;
  std::vector<int> crop;
  std::string camera;  // --camera fx,fy,cx,cy[,k1,k2,p1,p2,k3]
};
void add_run_flags(CLI::App& command, RunRequest& request, RunFlags& flags);

// `run --follow DIR` / `run --stdin` (live.cc): frames as they arrive.
struct LiveFlags {
  std::string follow;         // the folder to follow
  bool stdin_paths = false;   // paths (and timestamps) line by line on stdin
  double idle_timeout_s = 0;  // --follow ends after this long without a frame (0: on Ctrl-C)
  bool live() const { return !follow.empty() || stdin_paths; }
};
// Runs live and prints each pose to stdout as a TUM line as soon as it is known, the latency of
// each frame and the summary to stderr.
void run_live_and_print(const RunRequest& request, const LiveFlags& live);
// Applies the flags that were given on `command` (and only those) and validates the options.
void parse_run_flags(const CLI::App& command, const RunFlags& flags, RunRequest& request);
// --fps and --camera, the timestamps and intrinsics of inputs that have none (a plain folder of
// images, a video): `run` and `features`; parse_run_flags() reads --camera.
void add_source_flags(CLI::App& command, RunRequest& request, RunFlags& flags);
// --seed and --frames, shared by `synth` and `demo`.
void add_synth_flags(CLI::App& command, synth::SynthOptions& options);
// Renders a synthetic sequence into out_dir with progress on stderr.
void render_sequence(const std::string& out_dir, const synth::SynthOptions& options, bool quiet);
// --depth, --flow, --size and --steps of `features` and `train`; parse_size() turns the --size
// text into a size (InputError("--size") unless WIDTHxHEIGHT of at least 32x32).
void add_input_flags(CLI::App& command, stage2::PairInputOptions& inputs, std::string& size);
cv::Size parse_size(const std::string& text);
// The refiner's inputs of a sequence's pairs, from the cache or computed (with progress and
// stage 1's warnings on stderr): `features` and `train`.
stage2::CachedInputs cached_inputs(const io::Sequence& sequence, const Matcher& matcher,
                                   const RunRequest& request,
                                   const stage2::PairInputOptions& inputs,
                                   const std::string& cache_dir);
// Runs (with the refiner's stage where request.refiner_model names one) and prints what was
// written (and the metrics table when there is ground truth).
void run_and_print(const RunRequest& request);

}  // namespace matchloc::cli
