// Fuzzes the pose-file reader (io/trajectory_io.h): TUM, KITTI and the challenge CSV, by name or
// detected. The first byte picks the format and the timestamp order, the rest is the file. What
// reads must hold finite numbers only, and write back in its format and read again as as many
// trajectories and poses.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "fuzz_input.h"
#include "io/trajectory_io.h"

namespace {

using matchloc::Trajectory;
using matchloc::io::StampOrder;
using matchloc::io::TrajectoryFormat;

constexpr TrajectoryFormat kFormats[] = {TrajectoryFormat::automatic, TrajectoryFormat::tum,
                                         TrajectoryFormat::kitti, TrajectoryFormat::aisg};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  TrajectoryFormat format = kFormats[data[0] % 4];
  const StampOrder order =
      (data[0] / 4) % 2 ? StampOrder::non_decreasing : StampOrder::strictly_increasing;
  const std::string path = matchloc::fuzz::write_input("poses.txt", data + 1, size - 1);

  matchloc::fuzz::reject_quietly([&] {
    const TrajectoryFormat detected = matchloc::io::detect_trajectory_format(path);
    if (format == TrajectoryFormat::automatic) format = detected;
  });
  std::vector<Trajectory> read;
  matchloc::fuzz::reject_quietly(
      [&] { read = matchloc::io::read_trajectories(path, format, order); });
  if (read.empty() || format == TrajectoryFormat::automatic) return 0;
  for (const Trajectory& trajectory : read) {
    for (std::size_t i = 0; i < trajectory.size(); ++i) {
      const matchloc::Pose& pose = trajectory.poses[i];
      if (!std::isfinite(trajectory.stamps[i]) || !pose.R.allFinite() || !pose.t.allFinite())
        matchloc::fuzz::broken("a pose read with NaN or infinity");
    }
  }

  const std::string copy = (matchloc::fuzz::scratch_dir() / "copy.txt").string();
  matchloc::fuzz::reject_quietly([&] {
    matchloc::io::write_trajectories(copy, read, format);
    const std::vector<Trajectory> again = matchloc::io::read_trajectories(copy, format, order);
    if (again.size() != read.size()) matchloc::fuzz::broken("written back: other trajectories");
    for (std::size_t i = 0; i < read.size(); ++i) {
      if (again[i].size() != read[i].size()) matchloc::fuzz::broken("written back: other poses");
    }
  });
  return 0;
}
