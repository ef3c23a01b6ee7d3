// The path and timing of a synthetic sequence: frame times, camera poses, exposure.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/error.h"
#include "synth/noise.h"
#include "synth/path.h"
#include "synth/synth.h"

namespace matchloc::synth {
namespace {

constexpr double kStartTime = 2.0;  // the first frame comes once the car is under way

// Frame intervals: lognormal around the median with a heavier tail of slow frames, and now and
// then a gap (the camera stalls while the car keeps driving).
std::vector<double> frame_intervals(const SynthOptions& o) {
  Rng rng(hash_combine(o.seed, 0x74696d65ULL));
  const std::size_t count = static_cast<std::size_t>(o.frames) - 1;
  std::vector<double> intervals(count);
  bool any_gap = false;
  for (double& dt : intervals) {
    dt = rng.chance(0.1) ? o.median_interval * std::exp(0.35 + 0.5 * rng.normal())
                         : o.median_interval * std::exp(0.22 * rng.normal());
    dt = std::clamp(dt, 0.3 * o.median_interval, 6.0 * o.median_interval);
    if (rng.chance(o.gap_probability)) {
      dt = rng.uniform(o.min_gap, o.max_gap);
      any_gap = true;
    }
  }
  if (!any_gap && count >= 29 && o.gap_probability > 0) {
    const auto at =
        count / 4 + static_cast<std::size_t>(rng.uniform() * static_cast<double>(count / 2));
    intervals[at] = rng.uniform(o.min_gap, o.max_gap);
  }
  return intervals;
}

// The camera on the car: forward along the path, pitched down a little, with a slight sway
// that depends on the distance driven (so that the car standing still holds the camera still).
Pose scene_from_camera(const Drive& drive, double s, const SynthOptions& o) {
  const PathPoint point = drive.path().at(s);
  const double phase = 6.283185307179586 * unit(hash_combine(o.seed, 0x73776179ULL));
  const double pitch =
      o.camera_pitch + 0.005 * std::sin(s / 1.1 + phase) + 0.003 * std::sin(s / 0.37 + 2 * phase);
  const double roll = 0.004 * std::sin(s / 0.83 + 3 * phase);
  const Eigen::Vector3d forward(std::cos(point.heading), std::sin(point.heading), 0.0);
  const Eigen::Vector3d right(std::sin(point.heading), -std::cos(point.heading), 0.0);
  Eigen::Matrix3d level;  // camera axes (x right, y down, z forward) in the scene frame
  level << right, Eigen::Vector3d(0, 0, -1), forward;
  Pose pose;
  pose.R = level * rotation_about(Eigen::Vector3d::UnitX(), -pitch) *
           rotation_about(Eigen::Vector3d::UnitZ(), roll);
  pose.t = Eigen::Vector3d(point.position.x(), point.position.y(),
                           o.camera_height + 0.01 * std::sin(s / 0.61 + phase));
  return pose;
}

}  // namespace

void SynthOptions::validate() const {
  const auto fail = [](const std::string& problem) { throw InputError("synth", problem); };
  if (frames < 2) fail("--frames must be at least 2");
  if (frames > 100000) fail("--frames must be at most 100000");
  if (width < 16 || height < 16 || width > 8192 || height > 8192)
    fail("image size must be between 16 and 8192 pixels");
  if (!(focal_ratio > 0.1 && focal_ratio < 10)) fail("focal ratio must be in (0.1, 10)");
  if (!(camera_height > 0.3 && camera_height < 5)) fail("camera height must be in (0.3, 5) m");
  if (!(median_interval > 0.01 && median_interval < 60))
    fail("median interval must be in (0.01, 60) s");
  if (!(gap_probability >= 0 && gap_probability <= 1)) fail("gap probability must be in [0, 1]");
  if (!(min_gap > 0 && max_gap >= min_gap && max_gap < 3600))
    fail("gaps must satisfy 0 < min <= max < 3600 s");
  if (!(max_speed > 1 && max_speed <= 40)) fail("max speed must be in (1, 40] m/s");
  if (!(noise_sigma >= 0 && noise_sigma < 50)) fail("noise sigma must be in [0, 50)");
}

Camera synth_camera(const SynthOptions& o) {
  Camera camera;
  camera.fx = camera.fy = o.focal_ratio * o.width;
  camera.cx = 0.5 * (o.width - 1);
  camera.cy = 0.5 * (o.height - 1);
  camera.width = o.width;
  camera.height = o.height;
  // The road's normal in the camera pitched down by camera_pitch (its mean; the sway averages
  // out): scene down (0, 0, -1) through the camera's rotation (scene_from_camera).
  camera.mount = CameraMount{
      o.camera_height, Eigen::Vector3d(0, std::cos(o.camera_pitch), std::sin(o.camera_pitch))};
  return camera;
}

SynthSequence generate_sequence(const SynthOptions& o) {
  o.validate();
  SynthSequence sequence;
  sequence.camera = synth_camera(o);

  const std::vector<double> intervals = frame_intervals(o);
  std::vector<double> times{kStartTime};
  for (double dt : intervals) times.push_back(times.back() + dt);
  DriveLimits limits;
  limits.max_speed = o.max_speed;
  limits.min_cruise_speed = std::min(limits.min_cruise_speed, o.max_speed);
  limits.initial_speed = std::min(limits.initial_speed, o.max_speed);
  // No speed exceeds max_speed, so this length lasts at least until the last frame.
  const Drive drive = plan_drive(o.seed, times.back() * o.max_speed + 50.0, limits);

  Rng exposure(hash_combine(o.seed, 0x6578706fULL));
  double log_gain = 0, log_gamma = 0;
  for (std::size_t i = 0; i < times.size(); ++i) {
    SynthFrame frame;
    frame.timestamp = times[i] - times[0];
    const double s = drive.distance_at(times[i]);
    const Pose scene_pose = scene_from_camera(drive, s, o);
    if (i == 0) sequence.scene_from_world = scene_pose;
    frame.world_from_camera = sequence.scene_from_world.inverse() * scene_pose;
    frame.speed = drive.speed_at(times[i]);
    // Auto-exposure that drifts, with an occasional jump (entering shade, facing the sun).
    log_gain = 0.6 * log_gain + 0.15 * exposure.normal();
    if (exposure.chance(0.08)) log_gain += 0.45 * exposure.normal();
    log_gamma = 0.6 * log_gamma + 0.08 * exposure.normal();
    if (o.exposure_changes) {
      frame.gain = std::clamp(std::exp(log_gain), 0.45, 2.2);
      frame.gamma = std::clamp(std::exp(log_gamma), 0.75, 1.35);
    }
    sequence.frames.push_back(frame);
  }
  for (std::size_t i = 0; i < intervals.size(); ++i)
    if (intervals[i] > o.min_gap - 1e-9) sequence.gaps.push_back(i);
  return sequence;
}

std::string frame_name(std::size_t index) {
  char name[32];
  std::snprintf(name, sizeof name, "%06zu", index);
  return name;
}

io::Sequence folder_sequence(const SynthSequence& sequence, const std::string& dir) {
  io::Sequence out;
  out.id = "synth";
  out.source = dir;
  out.camera = sequence.camera;
  std::vector<Pose> poses;
  for (std::size_t i = 0; i < sequence.frames.size(); ++i) {
    io::Frame frame;
    frame.timestamp = sequence.frames[i].timestamp;
    frame.name = frame_name(i) + ".png";
    frame.image_path = dir + "/images/" + frame.name;
    out.frames.push_back(frame);
    poses.push_back(sequence.frames[i].world_from_camera);
  }
  out.ground_truth = std::move(poses);
  return out;
}

}  // namespace matchloc::synth
