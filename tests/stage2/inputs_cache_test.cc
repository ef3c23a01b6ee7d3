#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "inputs_sequence.h"
#include "matchers/factory.h"
#include "stage2/inputs/cache.h"

namespace matchloc::stage2 {
namespace {

namespace fs = std::filesystem;

bool same_mat(const cv::Mat& a, const cv::Mat& b) {
  if (a.type() != b.type() || a.size() != b.size()) return false;
  return std::memcmp(a.data, b.data, a.total() * a.elemSize()) == 0;  // NaN-safe, bitwise
}

void expect_same(const PairInput& a, const PairInput& b) {
  EXPECT_EQ(a.from, b.from);
  EXPECT_EQ(a.to, b.to);
  EXPECT_EQ(a.step, b.step);
  EXPECT_EQ(a.path, b.path);
  EXPECT_EQ(a.sample.dt, b.sample.dt);
  EXPECT_EQ(a.sample.camera.fx, b.sample.camera.fx);
  EXPECT_EQ(a.sample.camera.cy, b.sample.camera.cy);
  EXPECT_TRUE(a.sample.target.R == b.sample.target.R && a.sample.target.t == b.sample.target.t);
  EXPECT_TRUE(a.sample.stage1.R == b.sample.stage1.R && a.sample.stage1.t == b.sample.stage1.t);
  EXPECT_TRUE(same_mat(a.sample.image_a, b.sample.image_a));
  EXPECT_TRUE(same_mat(a.sample.image_b, b.sample.image_b));
  EXPECT_TRUE(same_mat(a.sample.depth_a, b.sample.depth_a));
  EXPECT_TRUE(same_mat(a.sample.depth_b, b.sample.depth_b));
  EXPECT_TRUE(same_mat(a.sample.flow, b.sample.flow));
}

TEST(PairCache, SecondCallReadsWhatTheFirstBuilt) {
  const io::Sequence& sequence = testing::inputs_sequence();
  const auto cache = testing::temp_dir("pair-cache-read");
  const auto matcher = make_matcher("sift");
  std::size_t progress_calls = 0;
  const auto count = [&](std::size_t, std::size_t) { ++progress_calls; };
  const CachedInputs first = load_or_build(sequence, *matcher, {}, {}, cache.string(), count);
  EXPECT_TRUE(first.built);
  EXPECT_GT(progress_calls, 0u);
  ASSERT_EQ(first.pairs.size(), sequence.frames.size() - 1);
  progress_calls = 0;
  const CachedInputs second = load_or_build(sequence, *matcher, {}, {}, cache.string(), count);
  EXPECT_FALSE(second.built);
  EXPECT_EQ(progress_calls, 0u);  // stage 1 did not run
  EXPECT_EQ(second.dir, first.dir);
  ASSERT_EQ(second.pairs.size(), first.pairs.size());
  for (std::size_t i = 0; i < first.pairs.size(); ++i) expect_same(first.pairs[i], second.pairs[i]);
}

TEST(PairCache, ChangedOptionBuildsUnderAnotherKey) {
  const io::Sequence& sequence = testing::inputs_sequence();
  const auto cache = testing::temp_dir("pair-cache-key");
  const auto matcher = make_matcher("sift");
  const CachedInputs first = load_or_build(sequence, *matcher, {}, {}, cache.string());
  PairInputOptions other;
  other.depth = "none";
  const CachedInputs changed = load_or_build(sequence, *matcher, {}, other, cache.string());
  EXPECT_TRUE(changed.built);
  EXPECT_NE(changed.dir, first.dir);
  OdometryOptions stage1;
  stage1.two_view.ransac.threshold_px = 1.5;
  const CachedInputs changed_stage1 = load_or_build(sequence, *matcher, stage1, {}, cache.string());
  EXPECT_TRUE(changed_stage1.built);
  EXPECT_NE(changed_stage1.dir, first.dir);
  EXPECT_NE(changed_stage1.dir, changed.dir);
  // The first key is still there and still read.
  EXPECT_FALSE(load_or_build(sequence, *matcher, {}, {}, cache.string()).built);
}

// Every option that moves a stage-1 pose is in the key: the scale (and the mount it reads, from
// the flags or camera.json) and the window's bundle adjustment, which amends the pairs after it.
TEST(PairCache, ScaleMountAndBundleAdjustmentAreInTheKey) {
  io::Sequence sequence = testing::inputs_sequence();
  const auto matcher = make_matcher("sift");
  const auto key = [&](const io::Sequence& s, const OdometryOptions& o) {
    return cache_key(cache_key_json(s, *matcher, o, {}, nlohmann::json::object()));
  };
  const OdometryOptions plain;
  const std::string first = key(sequence, plain);
  EXPECT_EQ(key(sequence, plain), first);
  OdometryOptions changed = plain;
  changed.heuristics.scale_source = ScaleSource::ground;
  EXPECT_NE(key(sequence, changed), first);
  changed = plain;
  changed.scale.ground_sigma *= 2;
  EXPECT_NE(key(sequence, changed), first);
  changed = plain;
  changed.bundle.window_frames = plain.bundle.window_frames + 1;
  EXPECT_NE(key(sequence, changed), first);
  changed = plain;
  changed.mount = CameraMount{1.65, Eigen::Vector3d::UnitY()};
  EXPECT_NE(key(sequence, changed), first);
  sequence.camera.mount = CameraMount{1.5, Eigen::Vector3d::UnitY()};
  const std::string mounted = key(sequence, plain);
  EXPECT_NE(mounted, first);
  sequence.camera.mount->height_m = 1.6;
  EXPECT_NE(key(sequence, plain), mounted);
}

TEST(PairCache, TruncatedFileIsRebuiltWithAWarning) {
  const io::Sequence& sequence = testing::inputs_sequence();
  const auto cache = testing::temp_dir("pair-cache-truncated");
  const auto matcher = make_matcher("sift");
  const CachedInputs first = load_or_build(sequence, *matcher, {}, {}, cache.string());
  const fs::path victim = fs::path(first.dir) / "pair_2_3.mlpair";
  ASSERT_TRUE(fs::exists(victim));
  fs::resize_file(victim, fs::file_size(victim) / 2);
  EXPECT_THROW(read_pair_input(victim.string()), InputError);
  const CachedInputs rebuilt = load_or_build(sequence, *matcher, {}, {}, cache.string());
  EXPECT_TRUE(rebuilt.built);
  ASSERT_FALSE(rebuilt.warnings.empty());
  EXPECT_NE(rebuilt.warnings.front().find("pair_2_3.mlpair"), std::string::npos)
      << rebuilt.warnings.front();
  ASSERT_EQ(rebuilt.pairs.size(), first.pairs.size());
  EXPECT_NO_THROW(read_pair_input(victim.string()));
  EXPECT_FALSE(load_or_build(sequence, *matcher, {}, {}, cache.string()).built);
}

TEST(PairCache, AlteredByteIsFound) {
  const io::Sequence& sequence = testing::inputs_sequence();
  const auto cache = testing::temp_dir("pair-cache-altered");
  const auto matcher = make_matcher("sift");
  PairInputOptions options;
  options.depth = "none";
  const CachedInputs first = load_or_build(sequence, *matcher, {}, options, cache.string());
  const fs::path file = fs::path(first.dir) / "pair_0_1.mlpair";
  const PairInput original = read_pair_input(file.string());
  expect_same(original, first.pairs[0]);
  {
    std::fstream f(file, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(static_cast<std::streamoff>(fs::file_size(file) - 10));
    f.put('\x7f');
  }
  EXPECT_THROW(read_pair_input(file.string()), InputError);
  std::ofstream(file, std::ios::trunc) << "garbage";
  EXPECT_THROW(read_pair_input(file.string()), InputError);
  EXPECT_THROW(read_pair_input((fs::path(first.dir) / "absent.mlpair").string()), InputError);
}

}  // namespace
}  // namespace matchloc::stage2
