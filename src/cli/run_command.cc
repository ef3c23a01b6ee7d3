#include <iostream>

#include "cli/commands.h"
#include "core/error.h"

namespace matchloc::cli {

void add_run_flags(CLI::App& command, RunRequest& request, RunFlags& flags) {
  OdometryOptions& odo = request.odometry;
  PoseOptions& pose = odo.pose;
  command.add_option("--every", request.read.every, "Keep every N-th frame")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  command.add_option("--phase", request.read.phase, "First frame kept by --every")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  command.add_option("--matcher", odo.matcher, "Matcher: " + CLI::detail::join(matcher_names()))
      ->capture_default_str();
  command.add_option("--weights", odo.matcher_options.weights,
                     "Learned matchers: the weights file (.safetensors; default: the model's file "
                     "under $MATCHLOC_MODELS or ../shared/models)");
  command.add_option("--device", odo.matcher_options.device, "Learned matchers: cpu or cuda")
      ->check(CLI::IsMember({"cpu", "cuda"}))
      ->capture_default_str();
  command
      .add_option("--max-features", odo.matcher_options.max_features,
                  "Features per image (default: the matcher's own, sift 8000, orb 3000)")
      ->check(CLI::PositiveNumber);
  command.add_option("--method", flags.method, "Robust estimator: ransac, magsac, gc-ransac")
      ->capture_default_str();
  command.add_option("--threshold", pose.threshold_px, "RANSAC threshold in pixels")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  command.add_option("--prob", pose.prob, "RANSAC confidence")
      ->check(CLI::Range(0.5, 1.0))
      ->capture_default_str();
  command.add_option("--scale", pose.fixed_translation_m, "Translation per pair in metres")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  command
      .add_option("--speed", pose.speed_mps,
                  "Speed in m/s: translation = speed * dt (replaces --scale)")
      ->check(CLI::PositiveNumber);
  command
      .add_option("--min-confident", pose.min_confident_matches,
                  "Fewer confident matches: no overlap, rotate by pi")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  command
      .add_option("--no-overlap-axis", flags.no_overlap_axis,
                  "Camera axis of the no-overlap rotation: y (upright camera) or x (on its side)")
      ->check(CLI::IsMember({"x", "y", "z"}))
      ->capture_default_str();
  command.add_option("--gap", odo.gap_threshold_s, "Flag pairs longer than this many seconds")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  command.add_option("--mask", odo.mask_path, "Mask image: non-zero where features are allowed")
      ->check(CLI::ExistingFile);
  command.add_option("--crop", flags.crop, "Use only the rectangle X Y W H")->expected(4);
  command.add_flag("!--no-static-mask", odo.detect_static_regions,
                   "Do not detect and mask static regions");
  command.add_option("--output-format", flags.output_format, "Trajectory format: tum, kitti, aisg")
      ->check(CLI::IsMember({"tum", "kitti", "aisg"}))
      ->capture_default_str();
  command.add_flag("-q,--quiet", request.quiet, "No progress on stderr");
}

void parse_run_flags(const RunFlags& flags, RunRequest& request) {
  request.read.format = io::parse_input_format(flags.format);
  request.output_format = io::parse_trajectory_format(flags.output_format);
  request.odometry.pose.method = parse_robust_method(flags.method);
  const int axis = flags.no_overlap_axis[0] - 'x';
  request.odometry.pose.no_overlap_axis = Eigen::Vector3d::Unit(axis);
  if (!flags.crop.empty()) {
    if (flags.crop[2] <= 0 || flags.crop[3] <= 0) {
      throw InputError("--crop", "width and height must be positive");
    }
    request.odometry.crop = cv::Rect(flags.crop[0], flags.crop[1], flags.crop[2], flags.crop[3]);
  }
}

void run_and_print(const RunRequest& request) {
  const RunSummary summary = run_to_folder(request);
  for (const std::string& warning : summary.warnings) std::cerr << "warning: " << warning << "\n";
  if (!summary.metrics_table.empty()) std::cout << summary.metrics_table << "\n";
  std::cout << summary.pairs << " pairs; wrote";
  for (const std::string& path : summary.written) std::cout << " " << path;
  std::cout << "\n";
}

void add_run_command(CLI::App& app) {
  auto request = std::make_shared<RunRequest>();
  auto flags = std::make_shared<RunFlags>();
  CLI::App* command = app.add_subcommand("run", "Estimate the trajectory of an image sequence");
  command
      ->add_option("input", request->input, "Folder, KITTI sequence, TUM folder or challenge CSV")
      ->required();
  command->add_option("--format", flags->format, "Input format: auto, folder, kitti, tum, aisg")
      ->capture_default_str();
  command->add_option("-o,--out", request->out_dir, "Output folder")->required();
  add_run_flags(*command, *request, *flags);
  command->callback([request, flags] {
    parse_run_flags(*flags, *request);
    run_and_print(*request);
  });
}

}  // namespace matchloc::cli
