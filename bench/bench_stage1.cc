// bench_stage1: speed and accuracy of the first stage (matcher + two-view pose) on KITTI 07 at
// 1 Hz, every matcher side by side.
//
// Pairs i -> i+10 (dt ~ 1.04 s), processed as a running trajectory: each frame is decoded and
// prepared once when it arrives, then matched with the frame ten before it. Times per pair are
// those of the new frame (decode, features) plus match and estimate; the table gives medians.
// R_r = angle of R_pred^T R_gt, R_t = |t| of inv(pred) * gt (the challenge metric per pair),
// with the translation magnitude fixed at 10 m and with speed * dt.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <map>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "bench_main.h"
#include "core/error.h"
#include "core/pose.h"
#include "io/image.h"
#include "io/sequence.h"
#include "matchers/factory.h"
#include "matching/allocator.h"
#include "pose/heuristics.h"
#include "pose/two_view.h"

namespace {

using namespace matchloc;
using Clock = std::chrono::steady_clock;

constexpr int kStep = 10;  // frames between the two images of a pair: 1 Hz from 10 Hz

// The KITTI sequence under root at 10 Hz with its ground truth.
io::Sequence read_kitti(const std::string& root) {
  io::ReadOptions options;
  options.format = io::InputFormat::kitti;
  std::vector<io::Sequence> sequences = io::read_sequences(root, options);
  if (sequences.size() != 1 || !sequences[0].ground_truth)
    throw InputError(root, "expected one KITTI sequence with ground-truth poses");
  return std::move(sequences[0]);
}

double ms_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

// What one pair measured; the stage times in milliseconds.
struct PairRecord {
  std::array<double, 4> ms{};  // decode, features, match, estimate
  double r_r = 0, r_t_fixed = 0, r_t_speed = 0;
  int features = 0, matches = 0, inliers = 0;
  PosePath path = PosePath::degenerate;
};

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double mean(const std::vector<double>& v) {
  double sum = 0;
  for (double x : v) sum += x;
  return sum / static_cast<double>(v.size());
}

template <typename Field>
std::vector<double> column(const std::vector<PairRecord>& records, Field field) {
  std::vector<double> values;
  for (const PairRecord& r : records) values.push_back(field(r));
  return values;
}

struct Settings {
  std::string data;
  int pairs = 150;
  double speed = 6.08;  // the sequence's mean speed over these frames, m/s
  bool per_pair = false;
  MatcherOptions matcher;
  TwoViewOptions pose;
};

std::vector<PairRecord> run_matcher(const std::string& name, const io::Sequence& kitti,
                                    const Settings& settings) {
  const auto matcher = make_matcher(name, settings.matcher);
  const HeuristicOptions constant;  // the paper's 10 m
  HeuristicOptions speed;
  speed.scale_source = ScaleSource::speed;
  speed.speed_mps = settings.speed;
  std::map<int, std::shared_ptr<const FrameFeatures>> recent;  // the last kStep frames
  std::vector<PairRecord> records;
  for (int frame = 0; frame < settings.pairs + kStep; ++frame) {
    PairRecord record;
    auto start = Clock::now();
    const cv::Mat gray = io::load_gray(kitti.frames[frame].image_path);
    record.ms[0] = ms_since(start);
    start = Clock::now();
    recent[frame] = matcher->prepare(gray, cv::Mat());
    record.ms[1] = ms_since(start);
    record.features = static_cast<int>(recent[frame]->locations().size());
    const int first = frame - kStep;
    if (first < 0) continue;

    start = Clock::now();
    const std::vector<Match> matches = matcher->match(*recent[first], *recent[frame]);
    record.ms[2] = ms_since(start);
    recent.erase(first);
    const double dt = kitti.frames[frame].timestamp - kitti.frames[first].timestamp;
    start = Clock::now();
    const TwoViewResult result = estimate_two_view(matches, kitti.camera, settings.pose);
    record.ms[3] = ms_since(start);

    const std::vector<Pose>& world_from_camera = *kitti.ground_truth;
    const Pose gt = world_from_camera[frame].inverse() * world_from_camera[first];
    const PairPose fixed_pose = apply_heuristics(result, dt, constant);
    const PairPose speed_pose = apply_heuristics(result, dt, speed);
    record.r_r = rotation_angle(fixed_pose.pose.R.transpose() * gt.R);
    record.r_t_fixed = (fixed_pose.pose.inverse() * gt).t.norm();
    record.r_t_speed = (speed_pose.pose.inverse() * gt).t.norm();
    record.matches = result.matches;
    record.inliers = result.estimator_inliers;
    record.path = fixed_pose.path;
    records.push_back(record);
    if (settings.per_pair)
      std::printf("  %s %3d->%3d matches %5d confident %5d inliers %5d R_r %.5f R_t %.2f %s\n",
                  name.c_str(), first, frame, result.matches, result.confident,
                  result.estimator_inliers, record.r_r, record.r_t_speed,
                  to_string(fixed_pose.path).c_str());
  }
  return records;
}

std::string load_average() {
  std::ifstream in("/proc/loadavg");
  std::string one, five, fifteen;
  in >> one >> five >> fifteen;
  return one + " " + five + " " + fifteen;
}

void print_row(const std::string& name, const std::vector<PairRecord>& records) {
  std::array<double, 4> stage{};
  for (int s = 0; s < 4; ++s)
    stage[s] = median(column(records, [s](const PairRecord& r) { return r.ms[s]; }));
  const double total = median(
      column(records, [](const PairRecord& r) { return r.ms[0] + r.ms[1] + r.ms[2] + r.ms[3]; }));
  const auto r_r = column(records, [](const PairRecord& r) { return r.r_r; });
  const auto r_t_fixed = column(records, [](const PairRecord& r) { return r.r_t_fixed; });
  const auto r_t_speed = column(records, [](const PairRecord& r) { return r.r_t_speed; });
  int heuristic = 0;
  for (const PairRecord& r : records) heuristic += r.path != PosePath::essential;
  std::printf(
      "%-6s %7.1f %8.1f %6.1f %8.1f %6.1f | %.5f %.5f %.5f | %5.2f %5.2f | %5.2f %5.2f | %6.0f "
      "%6.0f %6.0f %4d\n",
      name.c_str(), stage[0], stage[1], stage[2], stage[3], total, mean(r_r), median(r_r),
      *std::max_element(r_r.begin(), r_r.end()), mean(r_t_fixed), median(r_t_fixed),
      mean(r_t_speed), median(r_t_speed),
      median(column(records, [](const PairRecord& r) { return double(r.features); })),
      median(column(records, [](const PairRecord& r) { return double(r.matches); })),
      median(column(records, [](const PairRecord& r) { return double(r.inliers); })), heuristic);
}

}  // namespace

int main(int argc, char** argv) {
  Settings settings;
  settings.data = std::string(MATCHLOC_SHARED_DIR) + "/data/kitti";
  std::vector<std::string> matchers = matcher_names();
  std::string method = "ransac";
  int threads = 2;
  bool no_polish = false;
  CLI::App app{"Stage-1 speed and accuracy on KITTI 07 at 1 Hz"};
  app.add_option("--data", settings.data, "KITTI root (sequences/07, poses/07.txt)");
  app.add_option("--pairs", settings.pairs, "pairs i -> i+10 to run, from i = 0")
      ->check(CLI::Range(1, 150));
  app.add_option("--matchers", matchers, "matchers to compare")->delimiter(',');
  app.add_option("--method", method, "ransac, magsac, gc-ransac or prosac");
  app.add_option("--max-sample-matches", settings.pose.ransac.max_sample_matches,
                 "the robust estimator sees only this many of the most confident matches (0: all)");
  app.add_option("--threads", threads, "OpenCV and BLAS threads");
  app.add_option("--max-features", settings.matcher.max_features);
  app.add_option("--min-confidence", settings.pose.min_confidence);
  app.add_option("--threshold", settings.pose.ransac.threshold_px, "RANSAC threshold, px");
  app.add_option("--max-iterations", settings.pose.ransac.max_iterations,
                 "of the robust estimator");
  app.add_option("--speed", settings.speed, "m/s for the speed * dt translation heuristic");
  app.add_flag("--no-polish", no_polish, "skip the non-linear polish of the pose");
  app.add_flag("--per-pair", settings.per_pair, "print a line per pair");
  return bench::run_main("bench_stage1", app, argc, argv, [&] {
    settings.pose.ransac.method = parse_robust_method(method);
    settings.pose.polish.enabled = !no_polish;
    matchloc::configure_threads(threads);
    const bool reuse = keep_freed_memory_for_reuse();
    const io::Sequence kitti = read_kitti(settings.data);
    if (static_cast<int>(kitti.frames.size()) < settings.pairs + kStep)
      throw InputError(settings.data, "fewer frames than the pairs asked for");
    std::printf(
        "KITTI 07, %d pairs i -> i+%d, full resolution; cv::setNumThreads(%d) -> %d; "
        "method %s (best %d matches, 0: all), threshold %.2f px, polish %s, max_features %d, "
        "min_confidence %.2f\n",
        settings.pairs, kStep, threads, cv::getNumThreads(), method.c_str(),
        settings.pose.ransac.max_sample_matches, settings.pose.ransac.threshold_px,
        settings.pose.polish.enabled ? "on" : "off", settings.matcher.max_features,
        settings.pose.min_confidence);
    std::printf("freed memory kept for reuse: %s\n", reuse ? "yes" : "no");
    std::printf("load average before: %s\n", load_average().c_str());
    const char* header = "%-6s %7s %8s %6s %8s %6s | %-23s | %-11s | %-11s | %6s %6s %6s %4s\n";
    std::printf(header, "", "decode", "features", "match", "estimate", "total",
                "R_r rad: mean median max", "R_t 10 m", "R_t v*dt", "median", "median", "median",
                "heur");
    std::printf(header, "matcher", "ms", "ms", "ms", "ms", "ms", "", "mean median", "mean median",
                "feats", "matches", "inl", "");
    for (const std::string& name : matchers) {
      print_row(name, run_matcher(name, kitti, settings));
      std::fflush(stdout);
    }
    std::printf("load average after: %s\n", load_average().c_str());
    return 0;
  });
}
