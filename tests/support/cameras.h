// Cameras shared by tests of several layers.
#pragma once

#include "core/camera.h"

namespace matchloc::testing {

// The KITTI 07 left camera (calib.txt P0, 1226 x 370), no distortion.
inline Camera kitti_camera() {
  Camera camera;
  camera.fx = camera.fy = 707.0912;
  camera.cx = 601.8873;
  camera.cy = 183.1104;
  camera.width = 1226;
  camera.height = 370;
  return camera;
}

}  // namespace matchloc::testing
