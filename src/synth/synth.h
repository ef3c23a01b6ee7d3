// synth: low-frequency driving sequences with exact ground truth, deterministic by seed.
//
// A car drives through a procedural city (textured road with markings, facades with windows and
// shop signs, parked cars, lamp posts) on a path with turns, a u-turn and stops, at up to
// ~15 m/s. Frames come at heavy-tailed intervals around 1 s with occasional gaps of 10-60 s
// (the car keeps driving), the car's hood is in view, and exposure and gamma change between
// frames.
//
// write_sequence(DIR) writes the generic folder format that io::read_sequences reads, plus:
//   images/000000.png ...  8-bit colour frames
//   frames.csv, camera.json, groundtruth.txt (TUM, world_from_camera, world = first camera,
//                          OpenCV camera axes: x right, y down, z forward)
//   depth/000000.png ...   16-bit PNG, camera z in 1/256 m (KITTI depth convention, up to
//                          255.99 m); 0 where there is no surface (the sky)
//   flow/000000.flo ...    Middlebury .flo, ground-truth optical flow from frame i to i+1 (one
//                          file fewer than frames); unknown flow (occluded, or leaving the
//                          image) is 1e10 in both components, as Middlebury's tools expect
//   body_mask.png          8-bit, 255 on the vehicle body (the same in every frame)
//   synth.json             the options, per-frame speed/gain/gamma and the gaps
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/camera.h"
#include "core/pose.h"
#include "io/sequence.h"

namespace matchloc::synth {

struct SynthOptions {
  std::uint64_t seed = 1;
  int frames = 60;
  int width = 640, height = 480;
  double focal_ratio = 0.7;       // fx = fy = focal_ratio * width (a ~71 degree horizontal field)
  double camera_height = 1.5;     // metres above the road
  double camera_pitch = 0.04;     // radians, looking slightly down
  bool vehicle_body = true;       // the hood in the lower part of the image
  bool exposure_changes = true;   // per-frame gain and gamma
  double noise_sigma = 1.0;       // sensor noise, grey levels
  double median_interval = 1.0;   // seconds between frames (lognormal, heavy tail)
  double gap_probability = 0.03;  // per interval; a sequence of 30+ frames has at least one gap
  double min_gap = 10, max_gap = 60;  // seconds
  double max_speed = 15;              // m/s
  bool write_depth = true, write_flow = true;

  // Throws InputError naming "synth" for values that cannot make a sequence.
  void validate() const;
};

struct SynthFrame {
  double timestamp = 0;        // seconds since the first frame
  Pose world_from_camera;      // world = the first camera's frame
  double speed = 0;            // m/s at the frame's time
  double gain = 1, gamma = 1;  // pixel = 255 * (gain * radiance)^gamma
};

// The path and timing of a sequence, without rendering.
struct SynthSequence {
  Camera camera;
  // The renderer's scene frame (x east, y north, z up) from the world frame.
  Pose scene_from_world;
  std::vector<SynthFrame> frames;
  std::vector<std::size_t> gaps;  // i where frame i + 1 comes more than min_gap after frame i
};

// The camera of the options: square pixels, principal point at the image centre, no distortion,
// and its mount (camera_height, pitch) for the ground-plane scale.
Camera synth_camera(const SynthOptions& options);

SynthSequence generate_sequence(const SynthOptions& options);

// The generic-folder description of a sequence written to `dir` (image paths under dir/images).
io::Sequence folder_sequence(const SynthSequence& sequence, const std::string& dir);
std::string frame_name(std::size_t index);  // "000042"

struct RenderedFrame {
  cv::Mat image;  // CV_8UC3, BGR
  cv::Mat depth;  // CV_32F, camera z in metres, 0 on the sky
};

class Renderer {
 public:
  explicit Renderer(const SynthOptions& options);
  ~Renderer();
  Renderer(Renderer&&) noexcept;
  Renderer& operator=(Renderer&&) noexcept;

  RenderedFrame render(const SynthSequence& sequence, std::size_t index) const;
  // 255 where the vehicle body covers a pixel centre (all 0 without a body).
  const cv::Mat& body_mask() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

constexpr float kUnknownFlow = 1e10f;
inline bool flow_known(const cv::Vec2f& flow) {
  return std::abs(flow[0]) < 1e9f && std::abs(flow[1]) < 1e9f;
}

// Ground-truth flow (CV_32FC2, pixels) from a frame to the next, given both depths, the body
// mask (static in the image: flow 0) and the motion next_from_prev. Points on the sky move with
// the rotation only. A pixel's flow is unknown where its point leaves the image or is hidden in
// the next frame (the next frame's surface there does not map back to within a pixel of it).
cv::Mat ground_truth_flow(const cv::Mat& depth_from, const cv::Mat& depth_to,
                          const cv::Mat& body_mask, const Camera& camera,
                          const Pose& next_from_prev);

// The depth PNG encoding above; read_depth throws InputError for a missing or malformed file.
cv::Mat encode_depth(const cv::Mat& depth);
cv::Mat read_depth(const std::string& path);
// Reads a .flo file; throws InputError for a missing or malformed file.
cv::Mat read_flow(const std::string& path);

using Progress = std::function<void(std::size_t done, std::size_t total)>;

// Renders the sequence of `options` and writes it to out_dir as described above (creating it;
// existing files of the same names are replaced). Throws InputError for bad options or when
// out_dir cannot be written.
void write_sequence(const std::string& out_dir, const SynthOptions& options,
                    const Progress& progress = {});

}  // namespace matchloc::synth
