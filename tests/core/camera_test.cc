#include "core/camera.h"

#include <gtest/gtest.h>

#include <limits>

#include "core/error.h"
#include "support/cameras.h"

namespace matchloc {
namespace {

using testing::kitti_camera;

TEST(Camera, ValidCameraPasses) { EXPECT_NO_THROW(kitti_camera().validate("calib.txt")); }

TEST(Camera, RejectsNaNNonPositiveFocalAndOutsidePrincipalPoint) {
  Camera c = kitti_camera();
  c.fx = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(c.validate("x"), InputError);
  c = kitti_camera();
  c.fy = -1;
  EXPECT_THROW(c.validate("x"), InputError);
  c = kitti_camera();
  c.cx = 5000;
  EXPECT_THROW(c.validate("x"), InputError);
  c = kitti_camera();
  c.dist[0] = std::numeric_limits<double>::infinity();
  EXPECT_THROW(c.validate("x"), InputError);
}

TEST(Camera, ErrorNamesTheSource) {
  Camera c = kitti_camera();
  c.fx = 0;
  try {
    c.validate("/data/camera.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/data/camera.json"), std::string::npos);
  }
}

}  // namespace
}  // namespace matchloc
