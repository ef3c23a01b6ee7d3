#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "core/trajectory.h"

namespace matchloc::eval {

// Which two world axes the top view shows (horizontal, vertical). xz: the ground plane of a
// forward-looking camera whose first frame is the world (x right, z forward); xy: east and north
// of the challenge's world frame.
enum class PlotPlane { xz, xy };
PlotPlane parse_plot_plane(const std::string& name);  // "xz" or "xy"; throws InputError

// A pose whose pair took a heuristic, marked where the pair ends: the no-overlap rotation (a
// cross) or an assumed translation length where the run asked for a measured one (a dot).
enum class PlotMarkKind { rotation_heuristic, assumed_length };
struct PlotMark {
  std::size_t index = 0;  // of the estimate's pose
  PlotMarkKind kind = PlotMarkKind::rotation_heuristic;
};

struct PlotOptions {
  int width = 1000, height = 800;  // pixels
  PlotPlane plane = PlotPlane::xz;
  std::string title = "Trajectory, top view";
  using Bgr = std::array<unsigned char, 3>;
  Bgr estimate_colour{200, 110, 20};     // blue
  Bgr ground_truth_colour{60, 165, 60};  // green
  Bgr gap_colour{40, 80, 230};           // red
  std::vector<PlotMark> marks;
  Bgr rotation_mark_colour{20, 20, 170};  // dark red
  Bgr length_mark_colour{0, 140, 255};    // orange
};

// Draws the estimate over the ground truth (may be null) with equal axis scales, a metre grid,
// a legend and start markers, and writes it as PNG. The segments from estimate pose k to k + 1
// for k in gap_after_index are drawn dashed in their own colour, options.marks over the paths.
// Throws InputError naming the file when it cannot be written, the estimate is empty or a
// position is not finite; std::invalid_argument when a gap or mark index lies past the estimate.
void write_trajectory_plot(const std::string& png_path, const Trajectory& estimate,
                           const Trajectory* ground_truth,
                           const std::vector<std::size_t>& gap_after_index,
                           const PlotOptions& options = {});

}  // namespace matchloc::eval
