// Writing a synthetic sequence to disk, and reading back its depth and flow files.
#include <algorithm>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/video/tracking.hpp>
#include <system_error>

#include "core/error.h"
#include "synth/synth.h"

namespace matchloc::synth {
namespace fs = std::filesystem;
namespace {

constexpr double kDepthScale = 256.0;  // KITTI's depth PNGs: value / 256 = metres

void require_regular_file(const std::string& path) {
  std::error_code error;
  if (!fs::is_regular_file(path, error)) throw InputError(path, "file is missing");
}

void write_image(const fs::path& path, const cv::Mat& image) {
  bool written = false;
  try {
    written = cv::imwrite(path.string(), image);
  } catch (const cv::Exception& e) {
    throw InputError(path.string(), std::string("cannot write: ") + e.what());
  }
  if (!written) throw InputError(path.string(), "cannot write");
}

void create_folder(const fs::path& path) {
  std::error_code error;
  fs::create_directories(path, error);
  if (error || !fs::is_directory(path)) {
    throw InputError(path.string(),
                     "cannot create folder" + (error ? ": " + error.message() : std::string()));
  }
}

nlohmann::json describe(const SynthOptions& o, const SynthSequence& sequence) {
  nlohmann::json frames = nlohmann::json::array();
  for (const SynthFrame& f : sequence.frames)
    frames.push_back(
        {{"timestamp", f.timestamp}, {"speed", f.speed}, {"gain", f.gain}, {"gamma", f.gamma}});
  return {
      {"generator", "matchloc synth"},
      {"options",
       {{"seed", o.seed},
        {"frames", o.frames},
        {"width", o.width},
        {"height", o.height},
        {"focal_ratio", o.focal_ratio},
        {"camera_height", o.camera_height},
        {"camera_pitch", o.camera_pitch},
        {"vehicle_body", o.vehicle_body},
        {"exposure_changes", o.exposure_changes},
        {"noise_sigma", o.noise_sigma},
        {"median_interval", o.median_interval},
        {"gap_probability", o.gap_probability},
        {"min_gap", o.min_gap},
        {"max_gap", o.max_gap},
        {"max_speed", o.max_speed}}},
      {"gaps", sequence.gaps},
      {"depth", "depth/NNNNNN.png: uint16, camera z = value / 256 m, 0 = no surface (sky)"},
      {"flow", "flow/NNNNNN.flo: Middlebury, frame i -> i+1 in pixels, |value| > 1e9 = unknown"},
      {"frames", frames}};
}

}  // namespace

cv::Mat encode_depth(const cv::Mat& depth) {
  CV_Assert(depth.type() == CV_32F);
  cv::Mat encoded(depth.size(), CV_16U);
  for (int v = 0; v < depth.rows; ++v) {
    for (int u = 0; u < depth.cols; ++u) {
      const double value = std::round(depth.at<float>(v, u) * kDepthScale);
      encoded.at<std::uint16_t>(v, u) =
          value > 0 && value <= 65535 ? static_cast<std::uint16_t>(value) : 0;
    }
  }
  return encoded;
}

cv::Mat read_depth(const std::string& path) {
  require_regular_file(path);
  const cv::Mat encoded = cv::imread(path, cv::IMREAD_ANYDEPTH);
  if (encoded.empty()) throw InputError(path, "cannot decode depth image");
  if (encoded.type() != CV_16U) throw InputError(path, "depth image must be 16-bit single-channel");
  cv::Mat depth;
  encoded.convertTo(depth, CV_32F, 1.0 / kDepthScale);
  return depth;
}

cv::Mat read_flow(const std::string& path) {
  require_regular_file(path);
  // OpenCV allocates the size the header gives before it reads a value: check the header
  // against the file's length first, so that a corrupt one cannot ask for gigabytes.
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  const auto length = static_cast<std::uint64_t>(std::max<std::streamoff>(in.tellg(), 0));
  char magic[4] = {};
  std::int32_t size[2] = {0, 0};  // width, height
  in.seekg(0);
  in.read(magic, sizeof(magic));
  in.read(reinterpret_cast<char*>(size), sizeof(size));
  if (!in || std::memcmp(magic, "PIEH", sizeof(magic)) != 0)
    throw InputError(path, "not a Middlebury .flo file (bad magic or too short)");
  if (size[0] <= 0 || size[1] <= 0 ||
      length < 12 + 8 * static_cast<std::uint64_t>(size[0]) * static_cast<std::uint64_t>(size[1])) {
    throw InputError(path, "a .flo header of " + std::to_string(size[0]) + "x" +
                               std::to_string(size[1]) + " pixels in a file of " +
                               std::to_string(length) + " bytes (truncated or corrupt)");
  }
  cv::Mat flow;
  try {
    flow = cv::readOpticalFlow(path);
  } catch (const cv::Exception&) {
    // An unreadable file is reported below like any other malformed one.
  }
  if (flow.empty()) throw InputError(path, "not a Middlebury .flo file (bad magic or size)");
  return flow;
}

void write_sequence(const std::string& out_dir, const SynthOptions& options,
                    const Progress& progress) {
  const SynthSequence sequence = generate_sequence(options);
  const fs::path root(out_dir);
  create_folder(root / "images");
  if (options.write_depth) create_folder(root / "depth");
  if (options.write_flow) create_folder(root / "flow");
  const Renderer renderer(options);
  write_image(root / "body_mask.png", renderer.body_mask());
  const std::size_t count = sequence.frames.size();
  RenderedFrame previous;
  for (std::size_t i = 0; i < count; ++i) {
    RenderedFrame frame = renderer.render(sequence, i);
    const std::string name = frame_name(i);
    write_image(root / "images" / (name + ".png"), frame.image);
    if (options.write_depth)
      write_image(root / "depth" / (name + ".png"), encode_depth(frame.depth));
    if (options.write_flow && i > 0) {
      const Pose next_from_prev =
          sequence.frames[i].world_from_camera.inverse() * sequence.frames[i - 1].world_from_camera;
      const cv::Mat flow = ground_truth_flow(previous.depth, frame.depth, renderer.body_mask(),
                                             sequence.camera, next_from_prev);
      const fs::path flow_path = root / "flow" / (frame_name(i - 1) + ".flo");
      if (!cv::writeOpticalFlow(flow_path.string(), flow))
        throw InputError(flow_path.string(), "cannot write");
    }
    previous = std::move(frame);
    if (progress) progress(i + 1, count);
  }
  io::write_folder_metadata(out_dir, folder_sequence(sequence, out_dir));
  const fs::path json_path = root / "synth.json";
  std::ofstream json(json_path);
  json << describe(options, sequence).dump(2) << '\n';
  json.close();
  if (!json) throw InputError(json_path.string(), "cannot write");
}

}  // namespace matchloc::synth
