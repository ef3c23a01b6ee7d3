#pragma once

#include <array>
#include <string>
#include <vector>

#include "core/trajectory.h"

namespace matchloc::eval {

// Which two world axes the top view shows (horizontal, vertical). xz: the ground plane of a
// forward-looking camera whose first frame is the world (x right, z forward); xy: east and north
// of the challenge's world frame.
enum class PlotPlane { xz, xy };
PlotPlane parse_plot_plane(const std::string& name);  // "xz" or "xy"; throws InputError

struct PlotOptions {
  int width = 1000, height = 800;  // pixels
  PlotPlane plane = PlotPlane::xz;
  std::string title = "Trajectory, top view";
  using Bgr = std::array<unsigned char, 3>;
  Bgr estimate_colour{200, 110, 20};     // blue
  Bgr ground_truth_colour{60, 165, 60};  // green
  Bgr gap_colour{40, 80, 230};           // red
};

// Draws the estimate over the ground truth (may be null) with equal axis scales, a metre grid,
// a legend and start markers, and writes it as PNG. The segments from estimate pose k to k + 1
// for k in gap_after_index are drawn dashed in their own colour. Throws InputError naming the
// file when it cannot be written, the estimate is empty or a position is not finite.
void write_trajectory_plot(const std::string& png_path, const Trajectory& estimate,
                           const Trajectory* ground_truth,
                           const std::vector<std::size_t>& gap_after_index,
                           const PlotOptions& options = {});

}  // namespace matchloc::eval
