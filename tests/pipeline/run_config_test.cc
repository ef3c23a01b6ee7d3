// A run's config.json: every option written, read back to the same request, so that
// `run --config` repeats a run exactly; bad files named with the key at fault.
#include "pipeline/run_config.h"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "core/error.h"
#include "support/input_error.h"
#include "support/shared_data.h"
#include "synth/synth.h"

namespace matchloc {
namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

fs::path synthetic_sequence(const std::string& name, int frames) {
  synth::SynthOptions options;
  options.seed = 11;
  options.frames = frames;
  options.width = 320;
  options.height = 240;
  options.write_flow = false;
  options.write_depth = false;
  const fs::path dir = testing::temp_dir(name) / "sequence";
  synth::write_sequence(dir.string(), options);
  return dir;
}

TEST(RunConfig, RoundTripsEveryOption) {
  RunRequest request;
  request.input = "some/input";
  request.read.format = io::InputFormat::folder;
  request.read.frames = io::parse_frame_range("3:40");
  request.read.every = 3;
  request.read.phase = 1;
  request.matcher = "orb";
  request.matcher_options.max_features = 1234;
  request.odometry.two_view.ransac.method = RobustMethod::prosac;
  request.odometry.two_view.ransac.threshold_px = 1.25;
  request.odometry.two_view.ransac.max_sample_matches = 250;
  request.odometry.two_view.polish.enabled = false;
  request.odometry.two_view.min_confident_matches = 17;
  request.odometry.heuristics.scale_source = ScaleSource::speed;
  request.odometry.heuristics.speed_mps = 4.5;
  request.odometry.heuristics.no_overlap.axis = Eigen::Vector3d::UnitX();
  request.odometry.mask.detect_static_regions = false;
  request.odometry.mask.crop = cv::Rect(1, 2, 30, 40);
  request.odometry.gap_threshold_s = 7;
  request.odometry.scale.ground.fit_normal = true;
  request.odometry.scale.ground.normal_from_travel = false;
  request.odometry.scale.window_frames = 5;
  request.odometry.mount = CameraMount{1.65, Eigen::Vector3d(0, 0.99, 0.02)};
  request.camera_estimation.max_pairs = 25;
  request.camera_estimation.focal.principal_point_range = 0.02;
  request.output_format = io::TrajectoryFormat::kitti;
  request.save_matches = true;

  const fs::path file = testing::temp_dir("run-config-round-trip") / "config.json";
  const nlohmann::json written = run_config_json(request, "");
  std::ofstream(file) << written.dump(2);
  const RunRequest back = read_run_config(file.string());
  // Written again, the configuration is the same document: no option is lost on the way.
  EXPECT_EQ(run_config_json(back, ""), written);
  EXPECT_EQ(back.matcher, "orb");
  EXPECT_EQ(back.read.frames.first, 3u);
  EXPECT_EQ(back.odometry.heuristics.scale_source, ScaleSource::speed);
  EXPECT_EQ(back.odometry.two_view.ransac.method, RobustMethod::prosac);
  EXPECT_EQ(back.odometry.two_view.ransac.max_sample_matches, 250);
  ASSERT_TRUE(back.odometry.mask.crop);
  EXPECT_EQ(back.odometry.mask.crop->height, 40);
  EXPECT_TRUE(back.odometry.scale.ground.fit_normal);
  EXPECT_FALSE(back.odometry.scale.ground.normal_from_travel);
  EXPECT_EQ(back.odometry.scale.window_frames, 5u);
  ASSERT_TRUE(back.odometry.mount);
  EXPECT_EQ(back.odometry.mount->height_m, 1.65);
  EXPECT_TRUE(back.save_matches);
  EXPECT_EQ(back.camera_estimation.max_pairs, 25u);
  EXPECT_EQ(back.camera_estimation.focal.principal_point_range, 0.02);
}

TEST(RunConfig, BadFilesNameTheKey) {
  const fs::path dir = testing::temp_dir("run-config-bad");
  const auto write = [&](const std::string& text) {
    std::ofstream(dir / "config.json") << text;
    return (dir / "config.json").string();
  };
  testing::expect_input_error([&] { read_run_config(write("{\"matcher\": {\"nmae\": 1}}")); },
                              {"matcher.nmae"});
  testing::expect_input_error(
      [&] { read_run_config(write("{\"two_view\": {\"ransac\": {\"prob\": \"high\"}}}")); },
      {"two_view.ransac.prob"});
  testing::expect_input_error(
      [&] { read_run_config(write("{\"heuristics\": {\"scale_source\": \"speed\"}}")); },
      {"--speed"});
  testing::expect_input_error([&] { read_run_config(write("{\"read\": {\"frames\": \"9\"}}")); },
                              {"read.frames"});
  testing::expect_input_error([&] { read_run_config(write("{\"save_matches\": \"yes\"}")); },
                              {"save_matches"});
  // Values out of range, each named with the option at fault.
  testing::expect_input_error(
      [&] {
        read_run_config(
            write("{\"two_view\": {\"planar_seed\": {\"max_forward_turn_deg\": 200}}}"));
      },
      {"config.json", "forward turn", "[0, 180]"});
  testing::expect_input_error(
      [&] { read_run_config(write("{\"bundle\": {\"sequence_max_iterations\": 0}}")); },
      {"config.json", "bundle.sequence_max_iterations"});
  testing::expect_input_error(
      [&] { read_run_config(write("{\"bundle\": {\"weak_pair_inliers\": -1}}")); },
      {"config.json", "bundle.weak_pair_inliers"});
  testing::expect_input_error(
      [&] {
        read_run_config(
            write("{\"heuristics\": {\"no_overlap\": {\"lost_overlap_fov_fraction\": 1.5}}}"));
      },
      {"config.json", "field of view", "[0, 1]"});
  testing::expect_input_error(
      [&] {
        read_run_config(
            write("{\"heuristics\": {\"no_overlap\": {\"contradicted_inliers\": -1}}}"));
      },
      {"config.json", "contradicted inlier count"});
  testing::expect_input_error(
      [&] {
        read_run_config(
            write("{\"mount\": {\"height_m\": 1.5, \"reference_from_camera_deg\": [0, 200, 0]}}"));
      },
      {"config.json", "reference rotation", "under 180 degrees"});
  testing::expect_input_error(
      [&] { read_run_config(write("{\"scale\": {\"max_assumed_gap_s\": -1}}")); },
      {"config.json", "scale.max_assumed_gap_s"});
  testing::expect_input_error(
      [&] { read_run_config(write("{\"scale\": {\"max_lateral_acceleration\": 0}}")); },
      {"config.json", "scale.max_lateral_acceleration"});
  testing::expect_input_error(
      [&] { read_run_config(write("{\"camera_estimation\": {\"max_pairs\": 3}}")); },
      {"config.json", "camera_estimation.max_pairs"});
  testing::expect_input_error(
      [&] { read_run_config(write("{\"camera_estimation\": {\"focal\": {\"scan_steps\": 1}}}")); },
      {"config.json", "focal.scan_steps"});
  testing::expect_input_error(
      [&] { read_run_config(write("{\"camera_estimation\": {\"pairz\": 1}}")); },
      {"config.json", "camera_estimation.pairz"});
  testing::expect_input_error([&] { read_run_config(write("[1, 2")); }, {"not valid JSON"});
  testing::expect_input_error([&] { read_run_config((dir / "absent.json").string()); },
                              {"absent.json"});
}

TEST(RunConfig, ChangedWeightsAreRefused) {
  const fs::path dir = testing::temp_dir("run-config-weights");
  std::ofstream(dir / "w.safetensors") << "one";
  RunRequest request;
  request.input = "x";
  std::ofstream(dir / "config.json")
      << run_config_json(request, (dir / "w.safetensors").string()).dump();
  EXPECT_NO_THROW(read_run_config((dir / "config.json").string()));
  std::ofstream(dir / "w.safetensors") << "two";
  testing::expect_input_error([&] { read_run_config((dir / "config.json").string()); },
                              {"SHA-256"});
}

TEST(RunConfig, RepeatingARunFromItsConfigGivesTheSameTrajectory) {
  const fs::path sequence = synthetic_sequence("run-config-repeat", 8);
  RunRequest request;
  request.input = sequence.string();
  request.read.frames = io::parse_frame_range("1:7");
  request.odometry.heuristics.constant_m = 3.5;
  request.odometry.two_view.ransac.threshold_px = 1.1;
  request.out_dir = (sequence.parent_path() / "first").string();
  request.quiet = true;
  const RunSummary first = run_to_folder(request);
  EXPECT_EQ(first.pairs, 5u);  // frames 1..6

  RunRequest repeat = read_run_config((sequence.parent_path() / "first" / "config.json").string());
  repeat.out_dir = (sequence.parent_path() / "second").string();
  repeat.quiet = true;
  run_to_folder(repeat);
  const std::string a = slurp(sequence.parent_path() / "first" / "trajectory.txt");
  EXPECT_FALSE(a.empty());
  EXPECT_EQ(a, slurp(sequence.parent_path() / "second" / "trajectory.txt"));
  EXPECT_EQ(slurp(sequence.parent_path() / "first" / "config.json"),
            slurp(sequence.parent_path() / "second" / "config.json"));
  // The repeated run differs from a default one: the options did travel.
  RunRequest plain;
  plain.input = sequence.string();
  plain.out_dir = (sequence.parent_path() / "plain").string();
  plain.quiet = true;
  run_to_folder(plain);
  EXPECT_NE(a, slurp(sequence.parent_path() / "plain" / "trajectory.txt"));
}

}  // namespace
}  // namespace matchloc
