#include <filesystem>
#include <iostream>

#include "cli/commands.h"
#include "core/error.h"
#include "pipeline/run_config.h"
#include "stage2/refine/refiner_model.h"
#include "stage2/refine/refiner_stage.h"

namespace matchloc::cli {

namespace fs = std::filesystem;

void add_run_flags(CLI::App& command, RunRequest& request, RunFlags& flags) {
  OdometryOptions& odo = request.odometry;
  TwoViewOptions& two_view = odo.two_view;
  HeuristicOptions& heuristics = odo.heuristics;
  command.add_option("--every", request.read.every, "Keep every N-th frame")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  command.add_option("--phase", request.read.phase, "First frame kept by --every")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  command
      .add_option("--matcher", request.matcher, "Matcher: " + CLI::detail::join(matcher_names()))
      ->capture_default_str();
  command.add_option("--weights", request.matcher_options.weights,
                     "Learned matchers: the weights file (.safetensors; default: the model's file "
                     "under $MATCHLOC_MODELS or ../shared/models)");
  command.add_option("--device", request.matcher_options.device, "Learned matchers: cpu or cuda")
      ->check(CLI::IsMember({"cpu", "cuda"}))
      ->capture_default_str();
  command
      .add_option("--max-features", request.matcher_options.max_features,
                  "Features per image (default: the matcher's own, sift 8000, orb 3000)")
      ->check(CLI::PositiveNumber);
  command
      .add_option("--method", flags.method,
                  "Robust estimator: ransac, magsac, gc-ransac, prosac (samples the most "
                  "confident matches first)")
      ->capture_default_str();
  command
      .add_option("--max-sample-matches", two_view.ransac.max_sample_matches,
                  "The robust estimator sees only this many of the most confident matches, then "
                  "scores on all (0: all)")
      ->capture_default_str();
  command.add_option("--threshold", two_view.ransac.threshold_px, "RANSAC threshold in pixels")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  command.add_option("--prob", two_view.ransac.prob, "RANSAC confidence")
      ->check(CLI::Range(0.5, 1.0))
      ->capture_default_str();
  command
      .add_option("--scale-source", flags.scale_source,
                  "Translation magnitude: const (--scale per pair), speed (--speed * dt), ground "
                  "(the road under --camera-height, else const) or auto (ground, else the scale "
                  "carried over from the previous pair, else speed where given, else const)")
      ->check(CLI::IsMember({"const", "speed", "ground", "auto"}))
      ->capture_default_str();
  command.add_option("--scale", heuristics.constant_m, "Translation per pair in metres")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  command
      .add_option("--speed", heuristics.speed_mps,
                  "Speed in m/s: translation = speed * dt (implies --scale-source speed)")
      ->check(CLI::PositiveNumber);
  command
      .add_option("--camera-height", flags.camera_height,
                  "The camera's height above the road in metres (over camera.json's mount)")
      ->check(CLI::PositiveNumber);
  command
      .add_option("--ba", flags.bundle_mode,
                  "Bundle adjustment: off (the two-view poses), window (the last --ba-window "
                  "frames adjusted as each arrives, the pairs' lengths as priors) or full (the "
                  "window's, then the whole sequence at once at its end)")
      ->check(CLI::IsMember({"off", "window", "full"}))
      ->capture_default_str();
  command.add_flag("--paper", flags.paper,
                   "The paper's stage 1: --scale-source const --ba off --no-overlap-rule pi (flags "
                   "given with it override it)");
  command.add_option("--ba-window", odo.bundle.window_frames, "Frames the bundle adjustment sees")
      ->check(CLI::Range(3, 50))
      ->capture_default_str();
  command
      .add_option("--min-confident", two_view.min_confident_matches,
                  "Fewer confident matches: no overlap (see --no-overlap-rule)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  command
      .add_option("--no-overlap-axis", flags.no_overlap_axis,
                  "Camera axis of the no-overlap rotation: y (upright camera) or x (on its side)")
      ->check(CLI::IsMember({"x", "y", "z"}))
      ->capture_default_str();
  command
      .add_option("--no-overlap-rule", flags.no_overlap_rule,
                  "Pairs nothing measured: evidence (a degenerate pair's pure rotation, the turn "
                  "in progress continued, else straight on) or pi (the paper: pi about the axis)")
      ->check(CLI::IsMember({"evidence", "pi"}))
      ->capture_default_str();
  command.add_option("--gap", odo.gap_threshold_s, "Flag pairs longer than this many seconds")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  command
      .add_option("--mask", odo.mask.mask_path, "Mask image: non-zero where features are allowed")
      ->check(CLI::ExistingFile);
  command.add_option("--crop", flags.crop, "Use only the rectangle X Y W H")->expected(4);
  command.add_flag("!--no-static-mask", odo.mask.detect_static_regions,
                   "Do not detect and mask static regions");
  command.add_option("--output-format", flags.output_format, "Trajectory format: tum, kitti, aisg")
      ->check(CLI::IsMember({"tum", "kitti", "aisg"}))
      ->capture_default_str();
  command.add_flag("-q,--quiet", request.quiet, "No progress on stderr");
}

void add_source_flags(CLI::App& command, RunRequest& request, RunFlags& flags) {
  command.add_option_function<double>(
      "--fps", [&request](double fps) { request.read.fps = fps; },
      "Images: frame k at k / F s; video: the frame nearest each 1 / F s (default: every frame)");
  command.add_option("--camera", flags.camera,
                     "Intrinsics fx,fy,cx,cy[,k1,k2,p1,p2,k3] in pixels, or a camera.json with "
                     "them and a mount, as calibrate writes it (replaces the input's camera)");
}

void parse_run_flags(const CLI::App& command, const RunFlags& flags, RunRequest& request) {
  // Only what was given: the rest keeps the request's values (from --config, or the defaults).
  const auto given = [&](const char* name) {
    const CLI::Option* option = command.get_option_no_throw(name);
    return option != nullptr && option->count() > 0;
  };
  if (given("--format")) request.read.format = io::parse_input_format(flags.format);
  // Bound by run and features only (demo's --frames is the synthetic sequence's length).
  if (!flags.frames.empty()) request.read.frames = io::parse_frame_range(flags.frames);
  if (!flags.camera.empty()) {
    request.read.camera = io::parse_camera_flag(flags.camera);
    // A camera.json's mount (`matchloc calibrate`'s) is the run's; --camera-height may amend it.
    if (request.read.camera->mount) request.odometry.mount = request.read.camera->mount;
  }
  if (given("--output-format"))
    request.output_format = io::parse_trajectory_format(flags.output_format);
  if (given("--method"))
    request.odometry.two_view.ransac.method = parse_robust_method(flags.method);
  HeuristicOptions& heuristics = request.odometry.heuristics;
  if (flags.paper) {
    heuristics.scale_source = ScaleSource::constant;
    request.odometry.bundle.mode = BundleMode::off;
    heuristics.no_overlap.policy = NoOverlapPolicy::paper;
  }
  if (given("--speed")) heuristics.scale_source = ScaleSource::speed;
  if (given("--scale-source")) heuristics.scale_source = parse_scale_source(flags.scale_source);
  if (given("--ba")) request.odometry.bundle.mode = parse_bundle_mode(flags.bundle_mode);
  if (given("--camera-height")) {
    CameraMount mount = request.odometry.mount.value_or(CameraMount{});
    mount.height_m = flags.camera_height;
    request.odometry.mount = mount;
  }
  if (given("--no-overlap-axis"))
    heuristics.no_overlap.axis = Eigen::Vector3d::Unit(flags.no_overlap_axis[0] - 'x');
  if (given("--no-overlap-rule"))
    heuristics.no_overlap.policy = parse_no_overlap_policy(flags.no_overlap_rule);
  if (!flags.crop.empty()) {
    if (flags.crop[2] <= 0 || flags.crop[3] <= 0) {
      throw InputError("--crop", "width and height must be positive");
    }
    request.odometry.mask.crop =
        cv::Rect(flags.crop[0], flags.crop[1], flags.crop[2], flags.crop[3]);
  }
  request.odometry.validate();
}

void run_and_print(const RunRequest& request) {
  std::unique_ptr<stage2::RefinerStage> refiner;
  if (!request.refiner_model.empty()) {
    const stage2::RefinerDescription description =
        stage2::read_refiner_description(request.refiner_model);
    refiner = std::make_unique<stage2::RefinerStage>(
        stage2::refiner_registry("--refiner")
            .load((fs::path(request.refiner_model) / description.model).string(),
                  request.matcher_options.device),
        description.inputs, request.odometry.two_view.min_confidence,
        stage2::parse_refiner_use(request.refiner_use));
  }
  std::vector<const PairStage*> stages;
  if (refiner) stages.push_back(refiner.get());
  RunRequest told = request;
  // Where the timestamps and camera came from; -q keeps only the warnings.
  told.on_input_note = [quiet = request.quiet](const std::string& line) {
    if (!quiet || line.rfind("warning: ", 0) == 0) std::cerr << line << "\n";
  };
  const RunSummary summary = run_to_folder(told, stages);
  for (const std::string& warning : summary.warnings) std::cerr << "warning: " << warning << "\n";
  if (!summary.metrics_table.empty()) std::cout << summary.metrics_table << "\n";
  std::cout << summary.pairs << " pairs; wrote";
  for (const std::string& path : summary.written) std::cout << " " << path;
  std::cout << "\n";
}

void add_run_command(CLI::App& app) {
  auto request = std::make_shared<RunRequest>();
  auto flags = std::make_shared<RunFlags>();
  auto live = std::make_shared<LiveFlags>();
  CLI::App* command = app.add_subcommand("run", "Estimate the trajectory of an image sequence");
  // First, so that the flags given with it override what the file says (CLI11 runs the options'
  // callbacks in the order they were added).
  command->add_option_function<std::string>(
      "--config",
      [request](const std::string& path) {
        const RunRequest base = read_run_config(path);
        request->input = base.input;
        request->read = base.read;
        request->matcher = base.matcher;
        request->matcher_options = base.matcher_options;
        request->odometry = base.odometry;
        request->camera_estimation = base.camera_estimation;
        request->output_format = base.output_format;
        request->save_matches = base.save_matches;
        request->refiner_model = base.refiner_model;
        request->refiner_use = base.refiner_use;
      },
      "Repeat a run: its OUT/config.json (flags given with it override the file)");
  // After --config, before the flags: the stage-1 settings the model was trained behind, which
  // the flags given override.
  command->add_option_function<std::string>(
      "--refiner",
      [request](const std::string& model) {
        const stage2::RefinerDescription description = stage2::read_refiner_description(model);
        const RunRequest stage1 =
            run_config_from_json(description.stage1, refiner_description_file(model));
        request->matcher = stage1.matcher;
        request->matcher_options = stage1.matcher_options;
        request->odometry = stage1.odometry;
        request->refiner_model = model;
      },
      "Stage 2: refine every pair with the model that matchloc train wrote (its stage-1 "
      "settings unless flags say otherwise)");
  command
      ->add_option("--refiner-use", request->refiner_use,
                   "What the refined pose replaces: magnitude (where stage 1 measured R and the "
                   "direction, only the length), length (only the length, everywhere) or pose "
                   "(all, as the paper)")
      ->check(CLI::IsMember({"magnitude", "length", "pose"}))
      ->capture_default_str();
  command->add_option("input", request->input,
                      "Folder, KITTI sequence, TUM folder, challenge CSV, folder of images or "
                      "video file (or from --config)");
  command
      ->add_option("--format", flags->format,
                   "Input format: auto, folder, kitti, tum, aisg, images, video")
      ->capture_default_str();
  add_source_flags(*command, *request, *flags);
  CLI::Option* follow =
      command->add_option("--follow", live->follow,
                          "Live: the images that appear in this folder, in name order, each "
                          "pose printed as soon as known (ends on Ctrl-C or --idle-timeout)");
  CLI::Option* from_stdin =
      command->add_flag("--stdin", live->stdin_paths,
                        "Live: image paths line by line on stdin, each optionally followed by "
                        "its timestamp in seconds");
  follow->excludes(from_stdin);
  command
      ->add_option("--idle-timeout", live->idle_timeout_s,
                   "--follow ends after this many seconds without a new frame (0: on Ctrl-C)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  command->add_option("-o,--out", request->out_dir, "Output folder")->required();
  command->add_option("--frames", flags->frames,
                      "Only frames A:B of the input (B excluded; either end may be left out)");
  add_run_flags(*command, *request, *flags);
  command->add_flag("--save-matches", request->save_matches,
                    "Also draw each pair's matches over its two frames, inliers green, the rest "
                    "red: OUT/matches/<from>-<to>.jpg, linked from report.json");
  command->callback([command, request, flags, live] {
    if (live->live()) {
      if (!request->input.empty())
        throw InputError("run", "give INPUT or --follow/--stdin, not both");
      parse_run_flags(*command, *flags, *request);
      run_live_and_print(*request, *live);
      return;
    }
    if (request->input.empty()) throw InputError("run", "no input given (INPUT or --config FILE)");
    parse_run_flags(*command, *flags, *request);
    run_and_print(*request);
  });
}

}  // namespace matchloc::cli
