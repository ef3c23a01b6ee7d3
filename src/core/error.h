// core: geometry value types (Pose, Camera, Trajectory) and the error type for bad input.
// Nothing here depends on OpenCV or LibTorch.
#pragma once

#include <stdexcept>
#include <string>

namespace matchloc {

// A problem the user can fix (missing or corrupt file, bad calibration, unknown option).
// The CLI prints what() as one line on stderr and exits with code 2; any other exception is an
// internal error (exit 1).
class InputError : public std::runtime_error {
 public:
  InputError(const std::string& where, const std::string& problem)
      : std::runtime_error(where.empty() ? problem : where + ": " + problem) {}
};

}  // namespace matchloc
