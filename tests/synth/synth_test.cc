#include "synth/synth.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "core/error.h"
#include "io/sequence.h"
#include "support/input_error.h"
#include "support/shared_data.h"

namespace matchloc::synth {
namespace {

namespace fs = std::filesystem;

SynthOptions small_options(int width = 160, int frames = 40) {
  SynthOptions options;
  options.width = width;
  options.height = width * 3 / 4;
  options.frames = frames;
  return options;
}

// Exact images for geometric checks: no exposure changes, no sensor noise.
SynthOptions clean_options(int width, int frames) {
  SynthOptions options = small_options(width, frames);
  options.exposure_changes = false;
  options.noise_sigma = 0;
  return options;
}

double interval(const SynthSequence& s, std::size_t i) {
  return s.frames[i + 1].timestamp - s.frames[i].timestamp;
}

Pose next_from_prev(const SynthSequence& s, std::size_t i) {
  return s.frames[i + 1].world_from_camera.inverse() * s.frames[i].world_from_camera;
}

double mean_abs_difference(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat difference;
  cv::absdiff(a, b, difference);
  const cv::Scalar mean = cv::mean(difference);
  return (mean[0] + mean[1] + mean[2]) / 3;
}

std::string file_bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// --- path and timing ---------------------------------------------------------------------------

TEST(GenerateSequence, IsDeterministicBySeed) {
  SynthOptions options = small_options(160, 80);
  const SynthSequence a = generate_sequence(options), b = generate_sequence(options);
  options.seed = 2;
  const SynthSequence c = generate_sequence(options);
  ASSERT_EQ(a.frames.size(), 80u);
  bool differs = false;
  for (std::size_t i = 0; i < a.frames.size(); ++i) {
    EXPECT_EQ(a.frames[i].timestamp, b.frames[i].timestamp);
    EXPECT_EQ(a.frames[i].world_from_camera.matrix(), b.frames[i].world_from_camera.matrix());
    EXPECT_EQ(a.frames[i].gain, b.frames[i].gain);
    differs = differs || a.frames[i].timestamp != c.frames[i].timestamp ||
              a.frames[i].world_from_camera.matrix() != c.frames[i].world_from_camera.matrix();
  }
  EXPECT_TRUE(differs);
}

TEST(GenerateSequence, WorldIsTheFirstCameraAndTimeStartsAtZero) {
  const SynthSequence s = generate_sequence(small_options());
  EXPECT_TRUE(s.frames[0].world_from_camera.matrix().isIdentity(1e-12));
  EXPECT_EQ(s.frames[0].timestamp, 0.0);
  EXPECT_NEAR(s.camera.fx, 0.7 * 160, 1e-12);
  EXPECT_NEAR(s.camera.cx, 79.5, 1e-12);
  for (std::size_t i = 0; i + 1 < s.frames.size(); ++i) EXPECT_GT(interval(s, i), 0.0);
}

TEST(GenerateSequence, IntervalsAreHeavyTailedAroundOneSecondWithGaps) {
  SynthOptions options = small_options(160, 1500);
  const SynthSequence s = generate_sequence(options);
  std::vector<double> regular;
  std::size_t gaps = 0;
  for (std::size_t i = 0; i + 1 < s.frames.size(); ++i) {
    const double dt = interval(s, i);
    const bool gap = std::find(s.gaps.begin(), s.gaps.end(), i) != s.gaps.end();
    EXPECT_EQ(gap, dt >= options.min_gap) << "interval " << i << " of " << dt << " s";
    if (gap) {
      EXPECT_LE(dt, options.max_gap);
      ++gaps;
    } else {
      regular.push_back(dt);
    }
  }
  std::sort(regular.begin(), regular.end());
  const double median = regular[regular.size() / 2];
  const double p99 = regular[regular.size() * 99 / 100];
  const double p01 = regular[regular.size() / 100];
  EXPECT_NEAR(median, 1.0, 0.1);
  // Heavier on the right: a lognormal core with a tail of slow frames.
  EXPECT_GT(p99 / median, 2.0);
  EXPECT_LT(p99 / median, 5.0);
  EXPECT_GT(p99 / median, 1.3 * median / p01);
  // gap_probability 0.03 of 1499 intervals: ~45 expected.
  EXPECT_GE(gaps, 20u);
  EXPECT_LE(gaps, 80u);
}

TEST(GenerateSequence, DefaultLengthHasAGap) {
  SynthOptions options;
  for (options.seed = 1; options.seed <= 10; ++options.seed)
    EXPECT_FALSE(generate_sequence(options).gaps.empty()) << "seed " << options.seed;
}

TEST(GenerateSequence, SpeedStaysWithinTheLimitAndReachesIt) {
  SynthOptions options = small_options(160, 600);
  const SynthSequence s = generate_sequence(options);
  double fastest = 0;
  for (std::size_t i = 0; i + 1 < s.frames.size(); ++i) {
    EXPECT_LE(s.frames[i].speed, options.max_speed + 1e-9);
    // The camera moves along the path, so the straight line between frames is no longer.
    const double moved =
        (s.frames[i + 1].world_from_camera.t - s.frames[i].world_from_camera.t).norm();
    EXPECT_LE(moved / interval(s, i), options.max_speed * 1.001 + 0.05) << "frame " << i;
    fastest = std::max(fastest, s.frames[i].speed);
  }
  EXPECT_GT(fastest, 12.0);
}

TEST(GenerateSequence, HasStopsTurnsAndAUTurnWithLittleOverlap) {
  const SynthSequence s = generate_sequence(SynthOptions{});
  std::size_t longest_stop = 0, stop = 0;
  double sharpest = 0, total_turn = 0;
  for (std::size_t i = 0; i + 1 < s.frames.size(); ++i) {
    const Pose motion = next_from_prev(s, i);
    stop = motion.t.norm() < 1e-9 && rotation_angle(motion.R) < 1e-6 ? stop + 1 : 0;
    longest_stop = std::max(longest_stop, stop);
    total_turn += rotation_angle(motion.R);
    if (std::find(s.gaps.begin(), s.gaps.end(), i) == s.gaps.end())
      sharpest = std::max(sharpest, rotation_angle(motion.R));
  }
  EXPECT_GE(longest_stop, 3u);  // the car stands still for several frames
  EXPECT_GT(total_turn, 2 * 3.14159);
  // The u-turn turns the camera by most of its ~71 degree field of view between two frames
  // (one second or so apart).
  EXPECT_GT(sharpest, 1.1);
}

TEST(SynthOptions, RejectsValuesThatCannotMakeASequence) {
  const auto rejects = [](auto change) {
    SynthOptions options;
    change(options);
    EXPECT_THROW(generate_sequence(options), InputError);
  };
  rejects([](SynthOptions& o) { o.frames = 1; });
  rejects([](SynthOptions& o) { o.width = 0; });
  rejects([](SynthOptions& o) { o.focal_ratio = std::nan(""); });
  rejects([](SynthOptions& o) { o.max_gap = 5; });
  rejects([](SynthOptions& o) { o.max_speed = -1; });
  rejects([](SynthOptions& o) { o.gap_probability = 2; });
}

// --- rendering ---------------------------------------------------------------------------------

TEST(Renderer, IsDeterministicBySeed) {
  SynthOptions options = small_options();
  const SynthSequence s = generate_sequence(options);
  const RenderedFrame a = Renderer(options).render(s, 5), b = Renderer(options).render(s, 5);
  EXPECT_EQ(cv::norm(a.image, b.image, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(a.depth, b.depth, cv::NORM_INF), 0.0);
  options.seed = 2;
  const RenderedFrame c = Renderer(options).render(generate_sequence(options), 5);
  EXPECT_GT(mean_abs_difference(a.image, c.image), 10.0);
}

TEST(Renderer, BodyIsTheLowerPartOfEveryFrameAndOnlyExposureChangesIt) {
  const SynthOptions options = clean_options(160, 40);
  const SynthSequence s = generate_sequence(options);
  const Renderer renderer(options);
  const cv::Mat& mask = renderer.body_mask();
  const double area = cv::countNonZero(mask) / static_cast<double>(mask.total());
  EXPECT_GT(area, 0.08);
  EXPECT_LT(area, 0.3);
  EXPECT_EQ(cv::countNonZero(mask.rowRange(0, mask.rows * 6 / 10)), 0);
  EXPECT_EQ(cv::countNonZero(mask.row(mask.rows - 1)), mask.cols);

  const RenderedFrame first = renderer.render(s, 0), later = renderer.render(s, 25);
  cv::Mat body_difference, inner;
  cv::absdiff(first.image, later.image, body_difference);
  // Pixels on the body's outline are anti-aliased with the scene behind it.
  cv::erode(mask, inner, cv::Mat());
  EXPECT_EQ(cv::norm(body_difference, cv::NORM_INF, inner), 0.0);
  EXPECT_GT(cv::mean(body_difference, ~mask)[1], 10.0);  // the scene moved

  SynthOptions without = options;
  without.vehicle_body = false;
  const Renderer bare(without);
  EXPECT_EQ(cv::countNonZero(bare.body_mask()), 0);
  const RenderedFrame road = bare.render(s, 0);
  EXPECT_GT(cv::norm(road.image, first.image, cv::NORM_L1, mask) / cv::countNonZero(mask), 10.0);
}

TEST(Renderer, ExposureChangesTheWholeImage) {
  SynthOptions options = small_options(160, 40);
  options.noise_sigma = 0;
  const SynthSequence s = generate_sequence(options);
  // The car stands still at its first stop: only exposure differs between these frames.
  std::size_t i = 0;
  while (i + 1 < s.frames.size() && !(next_from_prev(s, i).t.norm() < 1e-9 &&
                                      std::abs(s.frames[i].gain / s.frames[i + 1].gain - 1) > 0.15))
    ++i;
  ASSERT_LT(i + 1, s.frames.size()) << "no stop with an exposure change";
  const Renderer renderer(options);
  const RenderedFrame a = renderer.render(s, i), b = renderer.render(s, i + 1);
  const cv::Mat& body = renderer.body_mask();
  for (const cv::Mat& region : {body, cv::Mat(~body)})
    EXPECT_GT(std::abs(cv::mean(b.image, region)[1] - cv::mean(a.image, region)[1]), 2.0);
}

TEST(Renderer, FramesAreRichInFeaturesAllOverTheImage) {
  const SynthOptions options = small_options(320, 40);
  const SynthSequence s = generate_sequence(options);
  const Renderer renderer(options);
  const auto orb = cv::ORB::create(3000);
  for (std::size_t i : {0, 12, 24, 36}) {
    cv::Mat gray;
    cv::cvtColor(renderer.render(s, i).image, gray, cv::COLOR_BGR2GRAY);
    std::vector<cv::KeyPoint> keypoints;
    orb->detect(gray, keypoints, ~renderer.body_mask());
    EXPECT_GT(keypoints.size(), 400u) << "frame " << i;
    // Spread: keypoints in most cells of a 4 x 3 grid over the image above the hood.
    std::vector<int> cells(12, 0);
    for (const cv::KeyPoint& k : keypoints)
      ++cells[std::min(static_cast<int>(k.pt.y * 3 / (0.8 * gray.rows)), 2) * 4 +
              static_cast<int>(k.pt.x * 4 / gray.cols)];
    EXPECT_GE(std::count_if(cells.begin(), cells.end(), [](int n) { return n >= 5; }), 9)
        << "frame " << i;
  }
}

TEST(Renderer, DepthIsPositiveExceptOnTheSky) {
  const SynthOptions options = small_options();
  const SynthSequence s = generate_sequence(options);
  const Renderer renderer(options);
  const RenderedFrame f = renderer.render(s, 0);
  // The hood is about a metre or two away; the sky fills part of the top row.
  EXPECT_GT(cv::countNonZero(f.depth.row(0) == 0), 0);
  double lo = 0, hi = 0;
  cv::minMaxLoc(f.depth, &lo, &hi, nullptr, nullptr, renderer.body_mask());
  EXPECT_GT(lo, 0.9);
  EXPECT_LT(hi, 2.0);
  cv::minMaxLoc(f.depth, &lo, &hi);
  EXPECT_GE(lo, 0.0);
  EXPECT_LE(hi, 250.0);
}

// --- ground-truth flow -------------------------------------------------------------------------

TEST(GroundTruthFlow, IsZeroOnTheBodyAndMostlyUnknownAcrossTheUTurn) {
  const SynthOptions options = clean_options(120, 60);
  const SynthSequence s = generate_sequence(options);
  const Renderer renderer(options);
  std::size_t sharpest = 0;
  for (std::size_t i = 0; i + 1 < s.frames.size(); ++i)
    if (rotation_angle(next_from_prev(s, i).R) > rotation_angle(next_from_prev(s, sharpest).R))
      sharpest = i;
  const auto known_fraction = [&](std::size_t i) {
    const cv::Mat flow =
        ground_truth_flow(renderer.render(s, i).depth, renderer.render(s, i + 1).depth,
                          renderer.body_mask(), s.camera, next_from_prev(s, i));
    std::size_t known = 0, scene = 0;
    for (int v = 0; v < flow.rows; ++v) {
      for (int u = 0; u < flow.cols; ++u) {
        const cv::Vec2f f = flow.at<cv::Vec2f>(v, u);
        if (renderer.body_mask().at<std::uint8_t>(v, u)) {
          EXPECT_EQ(f, cv::Vec2f(0, 0));
          continue;
        }
        ++scene;
        if (flow_known(f)) ++known;
      }
    }
    return static_cast<double>(known) / static_cast<double>(scene);
  };
  EXPECT_GT(known_fraction(1), 0.2);  // driving straight at ~9 m/s
  EXPECT_LT(known_fraction(sharpest), 0.05);
}

// --- files -------------------------------------------------------------------------------------

// A short sequence written to a folder of the test's own (ctest may run tests in parallel).
class WrittenSequence : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = matchloc::testing::temp_dir(
        std::string("synth-") + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    write_sequence(dir_.string(), options_, [this](std::size_t done, std::size_t total) {
      EXPECT_LE(done, total);
      ++progress_calls_;
    });
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& relative) const { return (dir_ / relative).string(); }

  fs::path dir_;
  const SynthOptions options_ = clean_options(200, 5);
  int progress_calls_ = 0;
};

TEST_F(WrittenSequence, IsTheGenericFolderFormatWithDepthFlowAndMask) {
  EXPECT_EQ(progress_calls_, 5);
  for (int i = 0; i < 5; ++i) {
    EXPECT_TRUE(fs::is_regular_file(path("images/" + frame_name(i) + ".png")));
    EXPECT_TRUE(fs::is_regular_file(path("depth/" + frame_name(i) + ".png")));
    EXPECT_EQ(fs::is_regular_file(path("flow/" + frame_name(i) + ".flo")), i < 4);
  }
  const cv::Mat mask = cv::imread(path("body_mask.png"), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(cv::countNonZero(mask != Renderer(options_).body_mask()), 0);
  std::ifstream json(path("synth.json"));
  EXPECT_NE(std::string(std::istreambuf_iterator<char>(json), {}).find("\"seed\": 1"),
            std::string::npos);

  const std::vector<io::Sequence> read = io::read_sequences(dir_.string(), {});
  ASSERT_EQ(read.size(), 1u);
  const SynthSequence expected = generate_sequence(options_);
  ASSERT_EQ(read[0].frames.size(), 5u);
  ASSERT_TRUE(read[0].ground_truth.has_value());
  EXPECT_NEAR(read[0].camera.fx, expected.camera.fx, 1e-12);
  EXPECT_EQ(read[0].camera.width, 200);
  for (std::size_t i = 0; i < 5; ++i) {
    EXPECT_NEAR(read[0].frames[i].timestamp, expected.frames[i].timestamp, 1e-9);
    EXPECT_TRUE((*read[0].ground_truth)[i].matrix().isApprox(
        expected.frames[i].world_from_camera.matrix(), 1e-9));
  }
}

TEST_F(WrittenSequence, FlowFilesAgreeWithDepthPosesAndImages) {
  const auto truth = *io::read_sequences(dir_.string(), {})[0].ground_truth;
  const Camera camera = generate_sequence(options_).camera;
  const cv::Mat body = cv::imread(path("body_mask.png"), cv::IMREAD_GRAYSCALE);
  std::mt19937 random(7);
  for (int i = 0; i < 4; ++i) {
    const cv::Mat depth = read_depth(path("depth/" + frame_name(i) + ".png"));
    const cv::Mat flow = read_flow(path("flow/" + frame_name(i) + ".flo"));
    cv::Mat image, next;
    cv::cvtColor(cv::imread(path("images/" + frame_name(i) + ".png")), image, cv::COLOR_BGR2GRAY);
    cv::cvtColor(cv::imread(path("images/" + frame_name(i + 1) + ".png")), next,
                 cv::COLOR_BGR2GRAY);
    ASSERT_EQ(flow.size(), depth.size());
    const Pose motion = truth[i + 1].inverse() * truth[i];
    int checked = 0;
    for (int attempt = 0; attempt < 20000 && checked < 300; ++attempt) {
      const int u = static_cast<int>(random() % depth.cols),
                v = static_cast<int>(random() % depth.rows);
      const cv::Vec2f f = flow.at<cv::Vec2f>(v, u);
      const float z = depth.at<float>(v, u);
      if (!flow_known(f) || z == 0 || body.at<std::uint8_t>(v, u)) continue;
      const Eigen::Vector3d point(z * (u - camera.cx) / camera.fx, z * (v - camera.cy) / camera.fy,
                                  z);
      const Eigen::Vector3d moved = motion * point;
      const double pu = camera.fx * moved.x() / moved.z() + camera.cx;
      const double pv = camera.fy * moved.y() / moved.z() + camera.cy;
      // The depth PNG keeps 1/256 m: a relative error of at most ~1e-3 for the nearest points,
      // which have the largest flow.
      const double tolerance = 0.02 + 0.002 * std::hypot(f[0], f[1]);
      EXPECT_NEAR(pu, u + f[0], tolerance) << "frame " << i << " pixel " << u << "," << v;
      EXPECT_NEAR(pv, v + f[1], tolerance) << "frame " << i << " pixel " << u << "," << v;
      ++checked;
    }
    EXPECT_EQ(checked, 300) << "frame " << i;

    // Warping the next image by the flow reproduces this one far better than not warping, and
    // better than a flow off by a pixel and a half.
    const auto warp_error = [&](float flow_scale, const cv::Vec2f& offset) {
      double error = 0;
      int known = 0;
      for (int v = 0; v < flow.rows; ++v) {
        for (int u = 0; u < flow.cols; ++u) {
          const cv::Vec2f f = flow.at<cv::Vec2f>(v, u);
          if (!flow_known(f) || body.at<std::uint8_t>(v, u)) continue;
          const cv::Vec2f to =
              cv::Vec2f(static_cast<float>(u), static_cast<float>(v)) + flow_scale * f + offset;
          cv::Mat sample;
          cv::getRectSubPix(next, cv::Size(1, 1), cv::Point2f(to[0], to[1]), sample, CV_32F);
          error += std::abs(sample.at<float>(0, 0) - image.at<std::uint8_t>(v, u));
          ++known;
        }
      }
      return error / std::max(known, 1);
    };
    const double warped = warp_error(1, {0, 0});
    EXPECT_LT(warped, 8.0) << "frame " << i;
    EXPECT_LT(warped, 0.5 * warp_error(0, {0, 0})) << "frame " << i;
    EXPECT_GT(warp_error(1, {1.5f, 0}), 1.2 * warped) << "frame " << i;
    EXPECT_GT(warp_error(1, {0, 1.5f}), 1.2 * warped) << "frame " << i;
  }
}

TEST(WriteSequence, SameSeedGivesTheSameBytes) {
  const fs::path a = matchloc::testing::temp_dir("synth-bytes-a");
  const fs::path b = matchloc::testing::temp_dir("synth-bytes-b");
  SynthOptions options = small_options(96, 3);
  write_sequence(a.string(), options);
  write_sequence(b.string(), options);
  std::size_t files = 0;
  for (const auto& entry : fs::recursive_directory_iterator(a)) {
    if (!entry.is_regular_file()) continue;
    ++files;
    EXPECT_EQ(file_bytes(entry.path()), file_bytes(b / fs::relative(entry.path(), a)))
        << entry.path();
  }
  EXPECT_EQ(files, 3u + 3u + 2u + 5u);  // images, depth, flow, mask + json + 3 metadata files
  options.seed = 9;
  write_sequence(b.string(), options);
  EXPECT_NE(file_bytes(a / "images/000001.png"), file_bytes(b / "images/000001.png"));
  fs::remove_all(a);
  fs::remove_all(b);
}

TEST(WriteSequence, ReportsBadInput) {
  const fs::path dir = matchloc::testing::temp_dir("synth-bad");
  const fs::path file = dir / "not-a-folder";
  std::ofstream(file) << "x";
  EXPECT_THROW(write_sequence(file.string(), small_options(32, 2)), InputError);
  SynthOptions bad = small_options(32, 2);
  bad.frames = 0;
  EXPECT_THROW(write_sequence((dir / "out").string(), bad), InputError);

  EXPECT_THROW(read_depth((dir / "missing.png").string()), InputError);
  cv::imwrite((dir / "eight-bit.png").string(), cv::Mat(4, 4, CV_8U, cv::Scalar(3)));
  EXPECT_THROW(read_depth((dir / "eight-bit.png").string()), InputError);
  EXPECT_THROW(read_depth(file.string()), InputError);
  EXPECT_THROW(read_flow((dir / "missing.flo").string()), InputError);
  EXPECT_THROW(read_flow(file.string()), InputError);
  fs::remove_all(dir);
}

// The input that crashed fuzz/flo_fuzzer.cc: a header of 2 x 352516432 pixels in a 13-byte file,
// for which OpenCV's reader asked for 5.6 GB before reading a value.
TEST(ReadFlow, RefusesAHeaderLargerThanTheFile) {
  const fs::path dir = matchloc::testing::temp_dir("synth-flo");
  const std::string huge = (dir / "huge.flo").string();
  std::ofstream(huge, std::ios::binary) << std::string("PIEH\x02\0\0\0\x50\xf9\x02\x15\x50", 13);
  matchloc::testing::expect_input_error([&] { read_flow(huge); },
                                        {huge, "2x352516432 pixels in a file of 13 bytes"});
  // One pixel short of its 2x1 header.
  const std::string truncated = (dir / "truncated.flo").string();
  std::ofstream(truncated, std::ios::binary)
      << std::string("PIEH\x02\0\0\0\x01\0\0\0\0\0\0\0\0\0\0\0", 20);
  matchloc::testing::expect_input_error([&] { read_flow(truncated); },
                                        {truncated, "truncated or corrupt"});
  fs::remove_all(dir);
}

}  // namespace
}  // namespace matchloc::synth
