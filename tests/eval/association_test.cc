#include "eval/association.h"

#include <gtest/gtest.h>

#include "core/error.h"

namespace matchloc::eval {
namespace {

Trajectory with_stamps(const std::vector<double>& stamps) {
  Trajectory trajectory;
  trajectory.stamps = stamps;
  trajectory.poses.resize(stamps.size());
  return trajectory;
}

Trajectory with_names(const std::vector<std::string>& names) {
  Trajectory trajectory = with_stamps(std::vector<double>(names.size(), 0.0));
  for (std::size_t i = 0; i < names.size(); ++i) trajectory.stamps[i] = static_cast<double>(i);
  trajectory.names = names;
  return trajectory;
}

std::string error_of(const Trajectory& gt, const Trajectory& est, PoseMatching matching,
                     double max_diff = 1e-6) {
  try {
    match_poses(gt, est, matching, max_diff);
  } catch (const InputError& error) {
    return error.what();
  }
  return "";
}

TEST(AssociateByTime, ShortTrajectoryDrivesAndFarPosesAreDropped) {
  // The estimate is shorter: each of its poses takes the nearest reference pose.
  const Association a = associate_by_time({0.0, 1.0, 2.0, 3.0, 4.0}, {0.005, 1.5, 2.995}, 0.01);
  EXPECT_EQ(a.reference, (std::vector<std::size_t>{0, 3}));
  EXPECT_EQ(a.estimate, (std::vector<std::size_t>{0, 2}));
  // The reference is shorter: it drives, in its order; 1.0 is as near 0.875 as 1.125.
  const Association b = associate_by_time({1.0, 2.0}, {0.5, 0.875, 1.125, 2.0, 3.0}, 0.2);
  EXPECT_EQ(b.reference, (std::vector<std::size_t>{0, 1}));
  EXPECT_EQ(b.estimate, (std::vector<std::size_t>{1, 3}));
}

TEST(AssociateByTime, TiesTakeTheFirstAndPosesMayRepeat) {
  // Equal counts: the estimate drives. 1.5 is as far from 1 as from 2: the first (1) wins.
  const Association a = associate_by_time({1.0, 2.0, 2.0}, {1.5, 2.0, 2.0}, 0.5);
  EXPECT_EQ(a.reference, (std::vector<std::size_t>{0, 1, 1}));
  EXPECT_EQ(a.estimate, (std::vector<std::size_t>{0, 1, 2}));
  EXPECT_EQ(associate_by_time({}, {1.0}, 1.0).size(), 0u);
}

TEST(MatchPoses, ByNameInAnyOrder) {
  const Trajectory gt = with_names({"a.png", "b.png", "c.png"});
  const Trajectory est = with_names({"c.png", "a.png"});
  EXPECT_EQ(resolve_matching(gt, est, PoseMatching::automatic), PoseMatching::by_name);
  const Association a = match_poses(gt, est, PoseMatching::automatic, 1e-6);
  EXPECT_EQ(a.reference, (std::vector<std::size_t>{2, 0}));
  EXPECT_EQ(a.estimate, (std::vector<std::size_t>{0, 1}));
  EXPECT_NE(error_of(gt, with_names({"a.png", "x.png"}), PoseMatching::automatic)
                .find("the estimated pose 'x.png' has no ground-truth pose of that name"),
            std::string::npos);
  EXPECT_NE(error_of(with_names({"a.png", "a.png"}), est, PoseMatching::by_name)
                .find("'a.png' appears twice"),
            std::string::npos);
  EXPECT_NE(error_of(with_stamps({0, 1}), est, PoseMatching::by_name).find("needs a name"),
            std::string::npos);
}

TEST(MatchPoses, ByTimestampWithinTheTolerance) {
  const Trajectory gt = with_stamps({10.0, 11.0, 12.0});
  const Trajectory est = with_stamps({11.0000001, 12.0});
  EXPECT_EQ(resolve_matching(gt, est, PoseMatching::automatic), PoseMatching::by_timestamp);
  const Association a = match_poses(gt, est, PoseMatching::automatic, 1e-6);
  EXPECT_EQ(a.reference, (std::vector<std::size_t>{1, 2}));
  const std::string message = error_of(gt, with_stamps({11.5}), PoseMatching::automatic);
  EXPECT_NE(message.find("the estimated pose at t = 11.5 s has no ground-truth pose within"),
            std::string::npos)
      << message;
  EXPECT_EQ(error_of(gt, with_stamps({11.5}), PoseMatching::by_timestamp, 0.6), "");
}

TEST(MatchPoses, ByIndexNeedsEqualCounts) {
  const Association a =
      match_poses(with_stamps({0, 1, 2}), with_stamps({5, 6, 7}), PoseMatching::by_index, 1e-6);
  EXPECT_EQ(a.reference, (std::vector<std::size_t>{0, 1, 2}));
  EXPECT_NE(error_of(with_stamps({0, 1, 2}), with_stamps({0, 1}), PoseMatching::by_index)
                .find("the ground truth has 3 poses and the estimate 2"),
            std::string::npos);
  EXPECT_NE(error_of(with_stamps({0, 1}), Trajectory{}, PoseMatching::automatic).find("no poses"),
            std::string::npos);
}

TEST(MatchPoses, ModeNames) {
  for (const auto matching : {PoseMatching::automatic, PoseMatching::by_name,
                              PoseMatching::by_timestamp, PoseMatching::by_index}) {
    EXPECT_EQ(parse_pose_matching(to_string(matching)), matching);
  }
  EXPECT_THROW(parse_pose_matching("nearest"), InputError);
}

}  // namespace
}  // namespace matchloc::eval
