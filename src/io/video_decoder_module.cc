// libmatchloc_video.so: OpenCV's videoio behind the C entry point of video_decoder.h.
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <string>

#include "io/video_decoder.h"

namespace {

int report(int status, const std::string& text, char* message, std::size_t size) {
  if (size > 0) std::snprintf(message, size, "%s", text.c_str());
  return status;
}

std::string shortest(double value) {  // locale-independent, reads back to the same double
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, result.ptr);
}

std::string file_name(int index) {
  char name[32];
  std::snprintf(name, sizeof name, "%06d.png", index);
  return name;
}

struct Kept {
  int index;
  double stamp;
};

}  // namespace

extern "C" __attribute__((visibility("default"))) int matchloc_decode_video(
    const char* video, double fps, const char* out_dir, char* message, std::size_t message_size) {
  // FFmpeg logs its own errors ("moov atom not found") on stderr, a second line beside the
  // InputError's; OpenCV sets FFmpeg's level from this variable at its first use (-8: quiet),
  // unless the user set it.
  ::setenv("OPENCV_FFMPEG_LOGLEVEL", "-8", /*overwrite=*/0);
  cv::VideoCapture capture(video, cv::CAP_FFMPEG);
  if (!capture.isOpened()) {
    return report(kVideoCannotOpen, "cannot be opened as a video (OpenCV's FFmpeg backend)",
                  message, message_size);
  }
  const double native_fps = capture.get(cv::CAP_PROP_FPS);
  const std::string dir(out_dir);
  std::vector<Kept> kept;
  bool write_failed = false;
  // Written as they are kept: a long video's frames need not fit in memory.
  const auto keep = [&](int i, double stamp, const cv::Mat& image) {
    if (!kept.empty() && kept.back().index == i) return;
    kept.push_back({i, stamp});
    if (!cv::imwrite(dir + "/" + file_name(i), image)) write_failed = true;
  };
  cv::Mat previous, current;
  double previous_stamp = 0, target = 0;
  bool increasing = true;
  int index = 0;
  for (; capture.grab() && !write_failed; ++index) {
    const double stamp = capture.get(cv::CAP_PROP_POS_MSEC) / 1000.0;
    if (!capture.retrieve(current) || current.empty()) continue;
    if (!kept.empty() && !(stamp > previous_stamp)) increasing = false;
    if (fps <= 0) {
      keep(index, stamp, current);
    } else if (kept.empty()) {
      keep(index, stamp, current);
      target = stamp + 1.0 / fps;
    } else {
      // Every step passed by now takes the nearer of the previous and this frame.
      while (stamp >= target) {
        if (target - previous_stamp < stamp - target)
          keep(index - 1, previous_stamp, previous);
        else
          keep(index, stamp, current);
        target += 1.0 / fps;
      }
    }
    std::swap(previous, current);
    previous_stamp = stamp;
  }
  if (write_failed)
    return report(kVideoCannotWrite, dir + ": cannot write the frames", message, message_size);
  if (kept.empty())
    return report(kVideoNoFrames, "holds no decodable frames", message, message_size);
  int status = kVideoDecoded;
  if (!increasing) {
    if (!(native_fps > 0))
      return report(kVideoCannotOpen, "has neither increasing frame times nor a frame rate",
                    message, message_size);
    for (Kept& k : kept) k.stamp = k.index / native_fps;
    status = kVideoDecodedAtRate;
  }
  std::ofstream list(dir + "/frames.csv");
  list << "filename,timestamp\n";
  for (const Kept& k : kept) list << file_name(k.index) << ',' << shortest(k.stamp) << '\n';
  list.close();
  if (!list)
    return report(kVideoCannotWrite, dir + "/frames.csv: cannot write", message, message_size);
  return report(status,
                status == kVideoDecoded
                    ? "timestamps from the container"
                    : "the container's frame times do not increase: frame k at k / " +
                          shortest(native_fps) + " s",
                message, message_size);
}
