// Reproduces every case of ../shared/data/evo/expected.json (evo's own APE/RPE results on its
// test trajectories); the README there defines each step.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>

#include "eval/alignment.h"
#include "eval/association.h"
#include "eval/metrics.h"
#include "eval/statistics.h"
#include "io/trajectory_io.h"
#include "support/shared_data.h"

namespace matchloc::eval {
namespace {

constexpr const char* kEvoDir = "data/evo";

// The README's tightest tolerance, for every value: 1e-9 relative. Rotation angles follow
// SciPy 1.10.1's Markley method exactly, so KITTI needs no looser bound. The largest difference
// (5e-11) is a 0.3 mm RPE minimum computed from positions hundreds of metres from the origin.
constexpr double kTolerance = 1e-9;
// Values this small are rounding noise of an exact zero (a first pose against itself).
constexpr double kNoiseFloor = 1e-12;

std::string evo_path(const std::string& file) {
  return matchloc::testing::shared_path(std::string(kEvoDir) + "/" + file).string();
}

const nlohmann::json& expected() {
  static const nlohmann::json json = [] {
    std::ifstream in(evo_path("expected.json"));
    return nlohmann::json::parse(in);
  }();
  return json;
}

// Each file is parsed once per test binary. fr2_desk's ground truth repeats a timestamp, which
// evo accepts.
const Trajectory& trajectory(const std::string& file) {
  static std::map<std::string, Trajectory> cache;
  auto found = cache.find(file);
  if (found == cache.end()) {
    found =
        cache
            .emplace(file, io::read_trajectories(evo_path(file), io::TrajectoryFormat::automatic,
                                                 io::StampOrder::non_decreasing)
                               .at(0))
            .first;
  }
  return found->second;
}

std::vector<Pose> select(const std::vector<Pose>& poses, const std::vector<std::size_t>& indices) {
  std::vector<Pose> selected;
  for (std::size_t index : indices) selected.push_back(poses.at(index));
  return selected;
}

// The largest relative difference seen so far, by kind of value, for the summary line.
std::map<std::string, double>& max_relative_error() {
  static std::map<std::string, double> by_kind;
  return by_kind;
}

void expect_close(double actual, double expected, const std::string& kind,
                  const std::string& what) {
  const double difference = std::abs(actual - expected);
  double& max_error = max_relative_error()[kind];
  if (std::abs(expected) > kNoiseFloor) {
    max_error = std::max(max_error, difference / std::abs(expected));
  }
  EXPECT_TRUE(difference <= kTolerance * std::abs(expected) || difference <= kNoiseFloor)
      << what << ": " << actual << " vs evo's " << expected << " (relative "
      << difference / std::abs(expected) << ")";
}

struct CaseResult {
  std::size_t poses_used = 0;
  std::optional<Similarity> alignment;
  std::vector<IndexPair> pairs;
  std::vector<double> errors;
};

CaseResult compute(const nlohmann::json& c) {
  const nlohmann::json& options = c["options"];
  std::vector<Pose> reference = trajectory(c["ref_file"]).poses;
  std::vector<Pose> estimate = trajectory(c["est_file"]).poses;
  if (c["format"] == "tum") {
    const Association association =
        associate_by_time(trajectory(c["ref_file"]).stamps, trajectory(c["est_file"]).stamps,
                          options["association"]["max_diff_s"].get<double>());
    reference = select(reference, association.reference);
    estimate = select(estimate, association.estimate);
  }
  CaseResult result;
  result.poses_used = estimate.size();
  if (options["align"].get<bool>()) {
    result.alignment =
        align(reference, estimate,
              options["correct_scale"].get<bool>() ? Alignment::sim3 : Alignment::se3);
    if (!result.alignment) return result;
    estimate = result.alignment->apply(estimate);
  }
  const PoseRelation relation = parse_pose_relation(options["pose_relation"]);
  if (c["metric"] == "APE") {
    result.errors = ape_errors(reference, estimate, relation);
  } else {
    RpeOptions rpe;
    rpe.delta = options["delta"].get<double>();
    rpe.unit = parse_delta_unit(options["delta_unit"]);
    rpe.all_pairs = options["all_pairs"].get<bool>();
    rpe.rel_delta_tol = options["rel_delta_tol"].get<double>();
    result.pairs = rpe_pairs(estimate, rpe);
    result.errors = rpe_errors(reference, estimate, result.pairs, relation);
  }
  return result;
}

void check_case(const nlohmann::json& c) {
  const std::string name = c["name"];
  SCOPED_TRACE(name);
  const CaseResult result = compute(c);
  EXPECT_EQ(result.poses_used, c["num_poses_used"].get<std::size_t>());
  if (c.contains("alignment_result")) {
    ASSERT_TRUE(result.alignment.has_value());
    const nlohmann::json& a = c["alignment_result"];
    for (int row = 0; row < 3; ++row) {
      for (int col = 0; col < 3; ++col) {
        EXPECT_NEAR(result.alignment->R(row, col), a["rotation"][row][col].get<double>(), 1e-12);
      }
      expect_close(result.alignment->t(row), a["translation"][row].get<double>(), "alignment",
                   "translation");
    }
    expect_close(result.alignment->scale, a["scale"].get<double>(), "alignment", "scale");
  }
  if (c.contains("num_pairs")) {
    ASSERT_EQ(result.pairs.size(), c["num_pairs"].get<std::size_t>());
    for (std::size_t k = 0; k < c["first_pairs"].size(); ++k) {
      EXPECT_EQ(result.pairs[k], c["first_pairs"][k].get<IndexPair>());
    }
    EXPECT_EQ(result.pairs.back(), c["last_pair"].get<IndexPair>());
  }
  ASSERT_EQ(result.errors.size(), c["num_errors"].get<std::size_t>());
  for (std::size_t k = 0; k < c["first_errors"].size(); ++k) {
    expect_close(result.errors[k], c["first_errors"][k].get<double>(), "errors",
                 "error " + std::to_string(k));
  }
  expect_close(result.errors.back(), c["last_error"].get<double>(), "errors", "last error");
  const ErrorStats stats = compute_statistics(result.errors);
  const nlohmann::json& s = c["stats"];
  const std::map<std::string, double> actual = {
      {"rmse", stats.rmse}, {"mean", stats.mean}, {"median", stats.median}, {"std", stats.std},
      {"min", stats.min},   {"max", stats.max},   {"sse", stats.sse}};
  ASSERT_EQ(s.size(), actual.size());
  for (const auto& [key, value] : actual) {
    expect_close(value, s[key].get<double>(), "statistics", key);
  }
}

// The cases of one dataset (the name's first part), checked in one test so that its files are
// read once.
void check_dataset(const std::string& dataset) {
  std::size_t checked = 0;
  for (const nlohmann::json& c : expected()["cases"]) {
    const std::string name = c["name"];
    if (name.substr(0, name.find('/')) != dataset) continue;
    check_case(c);
    ++checked;
  }
  EXPECT_GT(checked, 0u) << "no case of " << dataset;
  std::cout << dataset << ": " << checked << " cases; max relative error so far:";
  for (const auto& [kind, error] : max_relative_error()) std::cout << " " << kind << " " << error;
  std::cout << "\n";
}

class EvoReproduction : public ::testing::Test {
 protected:
  void SetUp() override { MATCHLOC_REQUIRE_SHARED("data/evo/expected.json"); }
};

TEST_F(EvoReproduction, EveryCaseBelongsToATestedDataset) {
  const std::vector<std::string> datasets = {"kitti00_ORB",
                                             "kitti00_SPTAM",
                                             "tum_fr2_desk_ORB",
                                             "tum_fr2_desk_ORB_kf_mono",
                                             "tum_fr1_xyz_ORB_kf_mono",
                                             "tum_fr1_xyz_rgbdslam"};
  ASSERT_EQ(expected()["cases"].size(), 66u);
  for (const nlohmann::json& c : expected()["cases"]) {
    const std::string name = c["name"];
    EXPECT_NE(std::find(datasets.begin(), datasets.end(), name.substr(0, name.find('/'))),
              datasets.end())
        << name;
  }
}

TEST_F(EvoReproduction, Kitti00Orb) { check_dataset("kitti00_ORB"); }
TEST_F(EvoReproduction, Kitti00Sptam) { check_dataset("kitti00_SPTAM"); }
TEST_F(EvoReproduction, TumFr2DeskOrb) { check_dataset("tum_fr2_desk_ORB"); }
TEST_F(EvoReproduction, TumFr2DeskOrbMonocularKeyframes) {
  check_dataset("tum_fr2_desk_ORB_kf_mono");
}
TEST_F(EvoReproduction, TumFr1XyzOrbMonocularKeyframes) {
  check_dataset("tum_fr1_xyz_ORB_kf_mono");
}
TEST_F(EvoReproduction, TumFr1XyzRgbdslam) { check_dataset("tum_fr1_xyz_rgbdslam"); }

}  // namespace
}  // namespace matchloc::eval
