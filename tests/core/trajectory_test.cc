#include "core/trajectory.h"

#include <gtest/gtest.h>

namespace matchloc {
namespace {

TEST(Trajectory, ComposeThenRelativeIsIdentityMap) {
  std::vector<Pose> rel;
  for (int i = 0; i < 20; ++i) {
    Pose p;
    p.R = rotation_about(Eigen::Vector3d(0.1 * i, 1, 0.2), 0.05 * i);
    p.t = Eigen::Vector3d(0.3, -0.1 * i, 1.0);
    rel.push_back(p);
  }
  const std::vector<Pose> world = compose_relative(rel);
  ASSERT_EQ(world.size(), rel.size() + 1);
  EXPECT_LT((world.front().matrix() - Eigen::Matrix4d::Identity()).norm(), 1e-15);
  const std::vector<Pose> back = relative_motions(world);
  ASSERT_EQ(back.size(), rel.size());
  for (std::size_t i = 0; i < rel.size(); ++i) {
    EXPECT_LT((back[i].matrix() - rel[i].matrix()).norm(), 1e-12) << i;
  }
}

TEST(Trajectory, ForwardMotionMovesCameraAlongItsOpticalAxis) {
  // Camera 1 sees points 1 m closer: x_1 = x_0 - (0, 0, 1), so camera 1 sits at z = +1 in world.
  Pose rel;
  rel.t = Eigen::Vector3d(0, 0, -1);
  const std::vector<Pose> world = compose_relative({rel});
  EXPECT_NEAR(world[1].t.z(), 1.0, 1e-15);
}

}  // namespace
}  // namespace matchloc
