#include "io/trajectory_io.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>

#include "core/error.h"
#include "support/shared_data.h"

namespace matchloc::io {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::string write_file(const std::string& test, const std::string& name, const std::string& text) {
  const std::string path = (matchloc::testing::temp_dir(test) / name).string();
  std::ofstream(path) << text;
  return path;
}

// The InputError message of reading `text` as `format`; empty when it reads fine.
std::string read_error(const std::string& text,
                       TrajectoryFormat format = TrajectoryFormat::automatic,
                       StampOrder order = StampOrder::strictly_increasing) {
  const std::string path = write_file("trajectory-io-bad", "poses.txt", text);
  try {
    read_trajectories(path, format, order);
  } catch (const InputError& error) {
    const std::string message = error.what();
    EXPECT_EQ(message.rfind(path, 0), 0u) << "the message must start with the file: " << message;
    return message;
  }
  return "";
}

Trajectory random_trajectory(std::mt19937& rng, std::size_t n, double first_stamp) {
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> interval(0.2, 1.7);
  Trajectory trajectory;
  double stamp = first_stamp;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d axis(normal(rng), normal(rng), normal(rng));
    trajectory.poses.push_back(
        Pose{rotation_about(axis, 3.0 * normal(rng)),
             Eigen::Vector3d(normal(rng), normal(rng), normal(rng)) * 300.0});
    trajectory.stamps.push_back(stamp);
    stamp += interval(rng);
  }
  return trajectory;
}

void expect_same_trajectory(const Trajectory& expected, const Trajectory& actual,
                            double rotation_tolerance) {
  ASSERT_EQ(actual.size(), expected.size());
  EXPECT_EQ(actual.stamps, expected.stamps);  // bit-identical
  EXPECT_EQ(actual.names, expected.names);
  for (std::size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ(actual.poses[i].t, expected.poses[i].t) << "pose " << i;
    EXPECT_LE((actual.poses[i].R - expected.poses[i].R).cwiseAbs().maxCoeff(), rotation_tolerance)
        << "pose " << i;
  }
}

TEST(TrajectoryIo, TumRoundTripKeepsStampsAndPositionsBitIdentical) {
  std::mt19937 rng(3);
  const Trajectory trajectory = random_trajectory(rng, 200, 1311868164.363181);
  const std::string path = write_file("tum-round-trip", "poses.txt", "");
  write_trajectories(path, {trajectory}, TrajectoryFormat::tum);
  EXPECT_EQ(detect_trajectory_format(path), TrajectoryFormat::tum);
  const std::vector<Trajectory> read = read_trajectories(path);
  ASSERT_EQ(read.size(), 1u);
  expect_same_trajectory(trajectory, read[0], 1e-15);
}

TEST(TrajectoryIo, KittiRoundTripKeepsMatricesAsStoredAndIndexStamps) {
  std::mt19937 rng(4);
  Trajectory trajectory = random_trajectory(rng, 50, 0.0);
  for (std::size_t i = 0; i < trajectory.size(); ++i) {
    trajectory.stamps[i] = static_cast<double>(i);
    trajectory.poses[i].R *= 1.0 + 1e-7;  // not orthonormal, like KITTI files with 9 decimals
  }
  const std::string path = write_file("kitti-round-trip", "poses.txt", "");
  write_trajectories(path, {trajectory}, TrajectoryFormat::kitti);
  EXPECT_EQ(detect_trajectory_format(path), TrajectoryFormat::kitti);
  const std::vector<Trajectory> read = read_trajectories(path);
  ASSERT_EQ(read.size(), 1u);
  expect_same_trajectory(trajectory, read[0], 0.0);
}

TEST(TrajectoryIo, AisgRoundTripKeepsTrajectoriesIdsAndNames) {
  std::mt19937 rng(5);
  std::vector<Trajectory> trajectories;
  for (const char* id : {"7", "12"}) {
    Trajectory trajectory = random_trajectory(rng, 30, 1.6e9);
    trajectory.id = id;
    for (std::size_t i = 0; i < trajectory.size(); ++i) {
      trajectory.names.push_back(std::string(id) + "_" + std::to_string(i) + ".jpg");
    }
    trajectories.push_back(trajectory);
  }
  const std::string path = write_file("aisg-round-trip", "poses.csv", "");
  write_trajectories(path, trajectories, TrajectoryFormat::aisg);
  EXPECT_EQ(detect_trajectory_format(path), TrajectoryFormat::aisg);
  const std::vector<Trajectory> read = read_trajectories(path);
  ASSERT_EQ(read.size(), 2u);
  for (std::size_t k = 0; k < 2; ++k) {
    EXPECT_EQ(read[k].id, trajectories[k].id);
    expect_same_trajectory(trajectories[k], read[k], 1e-13);
  }
}

TEST(TrajectoryIo, AisgGroupsInterleavedRowsByIdInOrderOfFirstAppearance) {
  const std::string path = write_file("aisg-groups", "poses.csv",
                                      "Filename,TrajectoryId,Timestamp,Easting,Northing,Height,"
                                      "Roll,Pitch,Yaw\n"
                                      "b0.jpg,B,5,0,0,0,0,0,0\n"
                                      "a0.jpg,A,1,1,0,0,0,0,0\n"
                                      "b1.jpg,B,6,2,0,0,0,0,0\n"
                                      "a1.jpg,A,2,3,0,0,0,0,0\n");
  const std::vector<Trajectory> read = read_trajectories(path);
  ASSERT_EQ(read.size(), 2u);
  EXPECT_EQ(read[0].id, "B");
  EXPECT_EQ(read[1].id, "A");
  EXPECT_EQ(read[0].names, (std::vector<std::string>{"b0.jpg", "b1.jpg"}));
  EXPECT_EQ(read[1].stamps, (std::vector<double>{1, 2}));
  EXPECT_EQ(read[1].poses[1].t.x(), 3.0);
}

TEST(TrajectoryIo, AisgColumnsMayComeInAnyOrder) {
  const std::string path = write_file("aisg-order", "poses.csv",
                                      "TrajectoryId,Filename,Yaw,Pitch,Roll,Height,Northing,"
                                      "Easting,Timestamp\n"
                                      "1,x.png,90,0,0,3,2,1,10\n");
  const Trajectory read = read_trajectories(path).at(0);
  EXPECT_EQ(read.names.at(0), "x.png");
  EXPECT_EQ(read.poses[0].t, Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(read.stamps[0], 10.0);
  EXPECT_LT((read.poses[0].R * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY()).norm(), 1e-15);
}

TEST(TrajectoryIo, AisgRotationIsYawPitchRollAboutZYX) {
  const double roll = 10, pitch = -25, yaw = 130;
  const Eigen::Matrix3d expected = rotation_about(Eigen::Vector3d::UnitZ(), yaw * kPi / 180) *
                                   rotation_about(Eigen::Vector3d::UnitY(), pitch * kPi / 180) *
                                   rotation_about(Eigen::Vector3d::UnitX(), roll * kPi / 180);
  const Pose pose = pose_from_aisg(1, 2, 3, roll, pitch, yaw);
  EXPECT_LT((pose.R - expected).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_EQ(pose.t, Eigen::Vector3d(1, 2, 3));
  double r = 0, p = 0, y = 0;
  aisg_angles_deg(pose.R, r, p, y);
  EXPECT_NEAR(r, roll, 1e-12);
  EXPECT_NEAR(p, pitch, 1e-12);
  EXPECT_NEAR(y, yaw, 1e-12);
}

TEST(TrajectoryIo, AisgAnglesAtGimbalLockGiveTheSameRotation) {
  for (const double pitch : {90.0, -90.0}) {
    const Pose pose = pose_from_aisg(0, 0, 0, 30, pitch, 50);
    double r = 0, p = 0, y = 0;
    aisg_angles_deg(pose.R, r, p, y);
    EXPECT_NEAR(p, pitch, 1e-6);
    EXPECT_LT((pose_from_aisg(0, 0, 0, r, p, y).R - pose.R).cwiseAbs().maxCoeff(), 1e-7);
  }
}

TEST(TrajectoryIo, TumSkipsCommentsAndNormalisesTheQuaternion) {
  const std::string path = write_file("tum-parse", "poses.txt",
                                      "# timestamp tx ty tz qx qy qz qw\n"
                                      "\n"
                                      "1.5 1 2 3 0 0 0 2\n"
                                      "   # indented comment\n"
                                      "2.5\t4 5 6 0 0 2 2\r\n");
  const Trajectory read = read_trajectories(path).at(0);
  ASSERT_EQ(read.size(), 2u);
  EXPECT_EQ(read.stamps, (std::vector<double>{1.5, 2.5}));
  EXPECT_EQ(read.poses[0].R, Eigen::Matrix3d::Identity());
  EXPECT_LT((read.poses[1].R - rotation_about(Eigen::Vector3d::UnitZ(), kPi / 2)).norm(), 1e-15);
  EXPECT_TRUE(read.names.empty());
}

TEST(TrajectoryIo, FormatNames) {
  for (const auto format : {TrajectoryFormat::automatic, TrajectoryFormat::tum,
                            TrajectoryFormat::kitti, TrajectoryFormat::aisg}) {
    EXPECT_EQ(parse_trajectory_format(to_string(format)), format);
  }
  EXPECT_THROW(parse_trajectory_format("euroc"), InputError);
}

TEST(TrajectoryIoBadInput, MissingAndEmptyFiles) {
  EXPECT_THROW(read_trajectories("/nonexistent/poses.txt"), InputError);
  EXPECT_NE(read_error("").find("no poses"), std::string::npos);
  EXPECT_NE(read_error("# only a comment\n\n").find("no poses"), std::string::npos);
  const std::string header_only =
      read_error("Filename,TrajectoryId,Timestamp,Easting,Northing,Height,Roll,Pitch,Yaw\n");
  EXPECT_NE(header_only.find("no poses"), std::string::npos) << header_only;
}

TEST(TrajectoryIoBadInput, NamesTheLineAndTheProblem) {
  const std::string good = "1 0 0 0 0 0 0 1\n";
  struct Case {
    std::string text;
    std::string expected;
  };
  const std::vector<Case> cases = {
      {good + "# comment\n2 0 0 nan 0 0 0 1\n", "line 3: 'nan' is not a finite number"},
      {good + "2 0 0 inf 0 0 0 1\n", "line 2: 'inf' is not a finite number"},
      {good + "2 0 0 1e999 0 0 0 1\n", "line 2: '1e999' is out of the range"},
      {good + "2 0 0 x 0 0 0 1\n", "line 2: 'x' is not a number"},
      {good + "2 0 0 1.5.3 0 0 0 1\n", "line 2: '1.5.3' is not a number"},
      {good + "2 0 0 0 0 0 1\n", "line 2: expected 8 numbers"},
      {good + "0.5 0 0 0 0 0 0 1\n", "line 2: timestamp 0.5 comes before timestamp 1 of line 1"},
      {good + good, "line 2: timestamp 1 repeats"},
      {good + "2 0 0 0 0 0 0 0\n", "line 2: the quaternion is zero"},
      {good + "2 0 0 0 0 0 1e200 1\n", "line 2: the quaternion is too large to normalise"},
      {"1 2 3\n", "line 1: cannot tell the format from 3 columns"},
  };
  for (const Case& c : cases) {
    const std::string message = read_error(c.text);
    EXPECT_NE(message.find(c.expected), std::string::npos)
        << "got '" << message << "', expected '" << c.expected << "'";
  }
  EXPECT_NE(read_error("1 0 0 0 0 0 0 1 0 0 0 1\n1 0 0\n").find("line 2: expected 12 numbers"),
            std::string::npos);
  EXPECT_NE(read_error(good, TrajectoryFormat::kitti).find("line 1: expected 12 numbers"),
            std::string::npos);
}

TEST(TrajectoryIoBadInput, AisgRowsAndHeader) {
  const std::string header =
      "Filename,TrajectoryId,Timestamp,Easting,Northing,Height,Roll,Pitch,Yaw\n";
  struct Case {
    std::string text;
    std::string expected;
  };
  const std::vector<Case> cases = {
      {"Filename,TrajectoryId,Timestamp,Easting,Northing,Height,Roll,Pitch\n",
       "line 1: the header lacks column 'Yaw'"},
      {"a.jpg,1,1,0,0,0,0,0,0\n", "line 1: the header lacks column 'Filename'"},
      {header + "a.jpg,1,1,0,0,0,0,0\n", "line 2: expected 9 comma-separated columns, found 8"},
      {header + "a.jpg,1,1,0,0,NaN,0,0,0\n", "line 2: 'NaN' is not a finite number"},
      {header + "a.jpg,,1,0,0,0,0,0,0\n", "line 2: the TrajectoryId is empty"},
      {header + "a.jpg,1,,0,0,0,0,0,0\n", "line 2: '' is not a number"},
      {header + "a.jpg,1,2,0,0,0,0,0,0\nb.jpg,2,1,0,0,0,0,0,0\nc.jpg,1,2,0,0,0,0,0,0\n",
       "line 4: timestamp 2 repeats timestamp 2 of line 2 (trajectory 1)"},
  };
  for (const Case& c : cases) {
    const std::string message = read_error(c.text, TrajectoryFormat::aisg);
    EXPECT_NE(message.find(c.expected), std::string::npos)
        << "got '" << message << "', expected '" << c.expected << "'";
  }
  // Each trajectory is sorted on its own: interleaved ids need no global order.
  EXPECT_EQ(read_error(header + "a,1,5,0,0,0,0,0,0\nb,2,1,0,0,0,0,0,0\nc,1,6,0,0,0,0,0,0\n"), "");
}

TEST(TrajectoryIoBadInput, NonDecreasingOrderAcceptsRepeatsButNotReversals) {
  const std::string repeated = "1 0 0 0 0 0 0 1\n1 1 0 0 0 0 0 1\n";
  EXPECT_EQ(read_error(repeated, TrajectoryFormat::tum, StampOrder::non_decreasing), "");
  EXPECT_NE(read_error(repeated + "0.5 0 0 0 0 0 0 1\n", TrajectoryFormat::tum,
                       StampOrder::non_decreasing)
                .find("line 3: timestamp 0.5 comes before"),
            std::string::npos);
}

TEST(TrajectoryIoBadInput, Writers) {
  std::mt19937 rng(6);
  const Trajectory trajectory = random_trajectory(rng, 3, 0.0);
  EXPECT_THROW(
      write_trajectories("/nonexistent/dir/poses.txt", {trajectory}, TrajectoryFormat::tum),
      InputError);
  const std::string path = write_file("write-bad", "poses.txt", "");
  EXPECT_THROW(write_trajectories(path, {trajectory, trajectory}, TrajectoryFormat::kitti),
               InputError);
  Trajectory named = trajectory;
  named.names = {"a.jpg", "b,c.jpg", "d.jpg"};
  EXPECT_THROW(write_trajectories(path, {named}, TrajectoryFormat::aisg), InputError);
  Trajectory unstamped = trajectory;
  unstamped.stamps.pop_back();
  EXPECT_THROW(write_trajectories(path, {unstamped}, TrajectoryFormat::tum), std::invalid_argument);
  write_trajectories(path, {unstamped}, TrajectoryFormat::kitti);  // KITTI has no stamps
  EXPECT_EQ(read_trajectories(path).at(0).size(), 3u);
}

TEST(TrajectoryIo, RealTumGroundTruthRepeatsOneStamp) {
  MATCHLOC_REQUIRE_SHARED("data/evo/fr2_desk_groundtruth.txt");
  const std::string path = matchloc::testing::shared_path("data/evo/fr2_desk_groundtruth.txt");
  try {
    read_trajectories(path);
    ADD_FAILURE() << "the repeated stamp of line 10863 was accepted";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("line 10863: timestamp"), std::string::npos)
        << error.what();
  }
  const std::vector<Trajectory> read =
      read_trajectories(path, TrajectoryFormat::automatic, StampOrder::non_decreasing);
  ASSERT_EQ(read.size(), 1u);
  EXPECT_EQ(read[0].size(), 20957u);
}

}  // namespace
}  // namespace matchloc::io
