// io: frames that arrive while a run goes on (`matchloc run --follow DIR`, `--stdin`): image
// files as they appear in a folder, or paths read line by line.
#pragma once

#include <atomic>
#include <chrono>
#include <filesystem>
#include <istream>
#include <memory>
#include <optional>
#include <set>
#include <string>

namespace matchloc::io {

struct FedFrame {
  std::string path;
  std::optional<double> timestamp;             // given with the path (--stdin), else none
  std::chrono::steady_clock::time_point seen;  // when the feed first saw it (for the latency)
};

class FrameFeed {
 public:
  virtual ~FrameFeed() = default;
  // The next frame, waiting for it; none at the end of the input or once `stop` is set.
  virtual std::optional<FedFrame> next(const std::atomic<bool>& stop) = 0;
  // What the frames come from, for errors and outputs.
  virtual std::string source() const = 0;
};

struct FollowOptions {
  double poll_s = 0.02;       // how often the folder is listed
  double idle_timeout_s = 0;  // the input ends after this long without a new frame (0: never)
};

// The .png/.jpg/.jpeg files that appear in `dir` (directly), in natural order: a file is handed
// over once its size has stayed the same over one poll (its writer is done with it); names that
// sort before the last one handed over are ignored (a frame must not arrive late). Files there
// at the start are handed over first. InputError when `dir` is not a folder.
std::unique_ptr<FrameFeed> follow_folder(const std::filesystem::path& dir,
                                         const FollowOptions& options);

// Lines "PATH [TIMESTAMP]": the last field is the timestamp in seconds when it is a number (a path
// may hold spaces); blank lines and lines starting with # are skipped; relative paths are taken
// from the working folder. The input ends at the end of the stream.
std::unique_ptr<FrameFeed> read_path_lines(std::istream& in, std::string source = "stdin");

}  // namespace matchloc::io
