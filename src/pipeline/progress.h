#pragma once

#include <chrono>
#include <cstddef>
#include <string>

namespace matchloc {

// Progress of long work on stderr: count, rate and ETA. Rewrites one line on a terminal and
// prints a line every 10 % otherwise (logs stay short). Disabled instances print nothing.
class Progress {
 public:
  Progress(std::string label, std::size_t total, bool enabled);
  ~Progress();
  void update(std::size_t done);
  void finish();

 private:
  std::string label_;
  std::size_t total_;
  bool enabled_;
  bool tty_;
  bool finished_ = false;
  int last_decile_ = -1;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace matchloc
