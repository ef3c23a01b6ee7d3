// bench_matchers: relative-pose accuracy of every matcher on real pairs with ground truth, in the
// protocol of SuperGlue and LoFTR, each matcher side by side with sift from the same run.
//
// Per pair: pose error = max(rotation error, translation-direction error) in degrees, where a
// pair without an essential-matrix pose has failed (error infinite); AUC at 5, 10 and 20 degrees
// as SuperGlue's pose_auc (eval/relative_pose_auc.h). Also the challenge metric per pair (R_r =
// angle of R_pred^T R_gt in radians; R_t = |t| of inv(pred) * gt in metres, the predicted
// translation scaled to the set's mean ground-truth step), matches, inliers, and the time of a
// pair as in a running trajectory: features of the newer image (every image is prepared once and
// kept while later pairs use it) + match + estimate; the tables give medians.
//
// Each pair's matches go to two estimators: the pipeline's estimate_two_view as configured, and
// "plain", findEssentialMat + recoverPose alone as in the Python reference figures; each of them
// once per robust method and limit on the estimator's matches asked for (--method ransac,prosac
// --max-sample-matches 0,300: every combination, each a table of its own, on the same matches).
//
// Sets: kitti = KITTI 07 pairs i -> i+10 (1226x370), tum = TUM fr3 pairs of consecutive frames
// ~1 s apart (640x480), and SuperGlue pair lists (--pairs FILE --images DIR).
#include <CLI/CLI.hpp>
#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <random>
#include <string>
#include <vector>

#include "bench_main.h"
#include "core/error.h"
#include "core/pose.h"
#include "eval/relative_pose_auc.h"
#include "eval/statistics.h"
#include "matchers/factory.h"
#include "matching/allocator.h"
#include "pair_sets.h"
#include "pose/heuristics.h"
#include "pose/two_view.h"

namespace {

using namespace matchloc;
using bench::PairSet;
using Clock = std::chrono::steady_clock;

constexpr double kInf = std::numeric_limits<double>::infinity();
const std::vector<double> kAucThresholds = {5, 10, 20};  // degrees

// The original Python models on the same pairs (issue 7: full resolution, 0.9 px RANSAC, prob
// 0.99999; sift with ratio 0.8 + mutual check, the others mutual nearest neighbours), AUC@5/10/20.
const std::map<std::pair<std::string, std::string>, std::array<double, 3>> kPythonReference = {
    {{"kitti", "sift"}, {88.1, 94.0, 97.0}},       {{"tum", "sift"}, {55.9, 72.4, 85.9}},
    {{"kitti", "xfeat"}, {85.4, 92.7, 96.3}},      {{"tum", "xfeat"}, {58.5, 75.1, 87.5}},
    {{"kitti", "aliked"}, {88.1, 94.1, 97.0}},     {{"tum", "aliked"}, {49.1, 71.3, 85.7}},
    {{"kitti", "aliked-t16"}, {88.1, 94.1, 97.0}}, {{"tum", "aliked-t16"}, {49.1, 71.3, 85.7}},
    {{"kitti", "aliked-n16"}, {86.9, 93.5, 96.7}}, {{"tum", "aliked-n16"}, {55.5, 77.3, 88.7}},
};

double ms_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

struct PairRecord {
  std::size_t first = 0, second = 0;
  double error_deg = kInf, rotation_deg = kInf, translation_deg = kInf;  // the protocol's
  double r_r = 0, r_t = 0;                                               // the challenge's
  int matches = 0, inliers = 0;
  PosePath path = PosePath::degenerate;
  double features_ms = 0, match_ms = 0, estimate_ms = 0;  // features: of the newer image

  double total_ms() const { return features_ms + match_ms + estimate_ms; }
};

// How a pair's pose is estimated from its matches.
struct Estimator {
  std::string name;  // "pipeline" or "plain", then the robust method and the limit, if any
  TwoViewOptions options;
};

// The protocol's and the challenge's errors of one estimate.
void score(const TwoViewResult& result, const PairPose& posed, const Pose& truth,
           PairRecord& record) {
  if (posed.path == PosePath::essential) {
    const eval::RelativePoseError error =
        eval::relative_pose_error(result.geometry->R, result.geometry->direction, truth);
    record.rotation_deg = error.rotation_deg;
    record.translation_deg = error.translation_deg;
    record.error_deg = error.max_deg();
  }
  record.r_r = rotation_angle(posed.pose.R.transpose() * truth.R);
  record.r_t = (posed.pose.inverse() * truth).t.norm();
  record.matches = result.matches;
  record.inliers = result.estimator_inliers;
  record.path = posed.path;
}

// Runs one matcher over a set's pairs in order, preparing each image once and dropping its
// features after the last pair that uses it; each pair's matches go to every estimator (their
// translation magnitude: the set's mean step), shuffled first when shuffle_seed >= 0 (OpenCV's
// RANSAC has a fixed seed, so the order of the matches is what varies its samples: runs with
// several seeds show how far its result moves by chance). The records, one list per estimator.
std::vector<std::vector<PairRecord>> run_pairs(const Matcher& matcher, const PairSet& set,
                                               const std::vector<Estimator>& estimators,
                                               bool per_pair, int shuffle_seed) {
  std::vector<std::size_t> last_use(set.images.size(), 0);
  for (std::size_t k = 0; k < set.pairs.size(); ++k)
    last_use[set.pairs[k].first] = last_use[set.pairs[k].second] = k;
  struct Prepared {
    std::shared_ptr<const FrameFeatures> features;
    cv::Size stored;
    double ms = 0;
  };
  std::map<std::size_t, Prepared> cache;  // references stay valid while others are inserted
  const auto prepare = [&](std::size_t index) -> const Prepared& {
    const auto found = cache.find(index);
    if (found != cache.end()) return found->second;
    Prepared prepared;
    const cv::Mat gray = bench::load_upright(set.images[index], prepared.stored);
    const auto start = Clock::now();
    prepared.features = matcher.prepare(gray, cv::Mat());
    prepared.ms = ms_since(start);
    return cache.emplace(index, std::move(prepared)).first->second;
  };

  std::vector<std::vector<PairRecord>> records(estimators.size());
  for (std::size_t k = 0; k < set.pairs.size(); ++k) {
    const bench::PosePair& pair = set.pairs[k];
    const Prepared& a = prepare(pair.first);
    const Prepared& b = prepare(pair.second);
    PairRecord record;
    record.first = pair.first;
    record.second = pair.second;
    record.features_ms = b.ms;
    const auto start = Clock::now();
    std::vector<Match> matches = matcher.match(*a.features, *b.features);
    record.match_ms = ms_since(start);
    const bench::PairImage& first = set.images[pair.first];
    matches = bench::in_first_camera(std::move(matches), first, a.stored, set.images[pair.second],
                                     b.stored);
    if (shuffle_seed >= 0) {
      std::mt19937 rng(static_cast<unsigned>(shuffle_seed) * 100003u + static_cast<unsigned>(k));
      std::shuffle(matches.begin(), matches.end(), rng);
    }
    for (std::size_t e = 0; e < estimators.size(); ++e) {
      HeuristicOptions heuristics;
      heuristics.constant_m = set.mean_step_m();
      const auto estimate_start = Clock::now();
      const TwoViewResult result = estimate_two_view(matches, first.camera, estimators[e].options);
      record.estimate_ms = ms_since(estimate_start);
      score(result, apply_heuristics(result, pair.dt, heuristics), pair.second_from_first, record);
      records[e].push_back(record);
      if (per_pair)
        std::printf("  %s %s %s %zu->%zu matches %5d inliers %5d error %7.3f deg R_r %.5f %s\n",
                    matcher.name().c_str(), set.name.c_str(), estimators[e].name.c_str(),
                    pair.first, pair.second, record.matches, record.inliers, record.error_deg,
                    record.r_r, to_string(record.path).c_str());
    }
    for (const std::size_t index : {pair.first, pair.second})
      if (last_use[index] == k) cache.erase(index);
  }
  return records;
}

template <typename Field>
std::vector<double> column(const std::vector<PairRecord>& records, Field field) {
  std::vector<double> values;
  for (const PairRecord& r : records) values.push_back(static_cast<double>(field(r)));
  return values;
}

// Mean and median (of an even count: the mean of the middle two) of one field.
template <typename Field>
eval::ErrorStats statistics(const std::vector<PairRecord>& records, Field field) {
  return eval::compute_statistics(column(records, field));
}

// What the tables and the JSON file show of one matcher on one set.
struct Summary {
  std::string matcher, estimator;
  std::vector<double> auc;  // percent, one per threshold
  double r_r_mean = 0, r_t_mean = 0, matches = 0, inliers = 0;
  int failed = 0;
  double features_ms = 0, match_ms = 0, estimate_ms = 0, total_ms = 0;  // medians
  std::vector<PairRecord> records;
};

Summary summarise(const std::string& matcher, const std::string& estimator,
                  std::vector<PairRecord> records) {
  Summary s;
  s.matcher = matcher;
  s.estimator = estimator;
  for (double area : eval::pose_auc(
           column(records, [](const PairRecord& r) { return r.error_deg; }), kAucThresholds))
    s.auc.push_back(100 * area);
  s.r_r_mean = statistics(records, [](const PairRecord& r) { return r.r_r; }).mean;
  s.r_t_mean = statistics(records, [](const PairRecord& r) { return r.r_t; }).mean;
  s.matches = statistics(records, [](const PairRecord& r) { return r.matches; }).median;
  s.inliers = statistics(records, [](const PairRecord& r) { return r.inliers; }).median;
  for (const PairRecord& r : records) s.failed += r.path != PosePath::essential;
  s.features_ms = statistics(records, [](const PairRecord& r) { return r.features_ms; }).median;
  s.match_ms = statistics(records, [](const PairRecord& r) { return r.match_ms; }).median;
  s.estimate_ms = statistics(records, [](const PairRecord& r) { return r.estimate_ms; }).median;
  s.total_ms = statistics(records, [](const PairRecord& r) { return r.total_ms(); }).median;
  s.records = std::move(records);
  return s;
}

void print_table(const PairSet& set, const std::vector<Summary>& rows) {
  std::printf("\n%s, %s estimator: %zu %s; R_t at the mean ground-truth step %.3f m\n",
              set.name.c_str(), rows.front().estimator.c_str(), set.pairs.size(),
              set.description.c_str(), set.mean_step_m());
  const char* header = "%-12s %6s %6s %6s %7s | %-8s %-8s | %7s %7s %6s | %7s %7s %7s %7s | %s\n";
  std::printf(header, "matcher", "AUC@5", "AUC@10", "AUC@20", "d@10", "R_r mean", "R_t mean",
              "matches", "inliers", "failed", "feat ms", "match", "est", "total",
              "Python AUC@5/10/20");
  std::printf(header, "", "", "", "", "vs sift", "rad", "m", "median", "median", "", "median",
              "median", "median", "median", "");
  const double sift_auc10 = rows.front().auc[1];  // sift runs first
  for (const Summary& s : rows) {
    std::string reference = "-";
    const auto found = kPythonReference.find({set.name, s.matcher});
    if (found != kPythonReference.end()) {
      char text[40];
      std::snprintf(text, sizeof text, "%.1f / %.1f / %.1f", found->second[0], found->second[1],
                    found->second[2]);
      reference = text;
    }
    std::printf(
        "%-12s %6.1f %6.1f %6.1f %+7.1f | %8.5f %8.3f | %7.0f %7.0f %6d | %7.1f %7.1f %7.1f "
        "%7.1f | %s\n",
        s.matcher.c_str(), s.auc[0], s.auc[1], s.auc[2], s.auc[1] - sift_auc10, s.r_r_mean,
        s.r_t_mean, s.matches, s.inliers, s.failed, s.features_ms, s.match_ms, s.estimate_ms,
        s.total_ms, reference.c_str());
  }
}

nlohmann::json to_json(const Summary& s) {
  nlohmann::json pairs = nlohmann::json::array();
  for (const PairRecord& r : s.records)
    pairs.push_back({{"first", r.first},
                     {"second", r.second},
                     {"error_deg", r.error_deg},  // inf (a failure) is written as null
                     {"rotation_deg", r.rotation_deg},
                     {"translation_deg", r.translation_deg},
                     {"r_r_rad", r.r_r},
                     {"r_t_m", r.r_t},
                     {"matches", r.matches},
                     {"inliers", r.inliers},
                     {"path", to_string(r.path)},
                     {"features_ms", r.features_ms},
                     {"match_ms", r.match_ms},
                     {"estimate_ms", r.estimate_ms}});
  nlohmann::json auc;
  for (std::size_t i = 0; i < kAucThresholds.size(); ++i)
    auc[std::to_string(static_cast<int>(kAucThresholds[i]))] = s.auc[i];
  return {{"matcher", s.matcher},
          {"estimator", s.estimator},
          {"auc_percent", auc},
          {"r_r_mean_rad", s.r_r_mean},
          {"r_t_mean_m", s.r_t_mean},
          {"matches_median", s.matches},
          {"inliers_median", s.inliers},
          {"failed", s.failed},
          {"median_ms",
           {{"features", s.features_ms},
            {"match", s.match_ms},
            {"estimate", s.estimate_ms},
            {"total", s.total_ms}}},
          {"pairs", pairs}};
}

std::string load_average() {
  std::ifstream in("/proc/loadavg");
  std::string one, five, fifteen;
  in >> one >> five >> fifteen;
  return one + " " + five + " " + fifteen;
}

// The pipeline's estimator as configured, and the Python reference's alone: findEssentialMat +
// recoverPose on every match the matcher gives, a pose whenever E has an inlier (SuperGlue's
// estimate_pose needs 5 matches), no polish, no stationary test. Each with every robust method
// and every limit on the estimator's matches; the name says which.
std::vector<Estimator> make_estimators(const std::string& which, const TwoViewOptions& pipeline,
                                       const std::vector<std::string>& methods,
                                       const std::vector<int>& sample_limits) {
  std::vector<Estimator> estimators;
  for (const std::string& method : methods) {
    for (const int limit : sample_limits) {
      TwoViewOptions options = pipeline;
      options.ransac.method = parse_robust_method(method);
      options.ransac.max_sample_matches = limit;
      options.ransac.validate();
      std::string suffix;
      if (methods.size() > 1 || sample_limits.size() > 1) suffix = " " + method;
      if (limit > 0) suffix += " on the best " + std::to_string(limit);
      Estimator plain{"plain" + suffix, options};
      plain.options.polish.enabled = false;
      plain.options.min_confidence = 0;
      plain.options.min_confident_matches = 5;
      plain.options.min_inliers = 1;
      plain.options.stationary.enabled = false;
      if (which != "plain") estimators.push_back({"pipeline" + suffix, options});
      if (which != "pipeline") estimators.push_back(plain);
    }
  }
  return estimators;
}

struct Settings {
  std::string shared = MATCHLOC_SHARED_DIR;
  std::string set = "all";
  std::string pairs_file, images_dir;
  std::vector<std::string> matchers = matcher_names();
  std::vector<std::string> weights;  // name=path
  std::vector<std::string> methods = {"ransac"};
  std::vector<int> sample_limits = {0};  // RansacOptions::max_sample_matches
  int threads = 2;
  int limit = 0;
  std::string estimator = "both";
  bool per_pair = false;
  int shuffle_seed = -1;
  std::string json;
  MatcherOptions matcher;
  TwoViewOptions pose;
};

// The sets asked for; a built-in set whose data is absent is skipped with one line.
std::vector<PairSet> load_sets(const Settings& settings, bool set_given) {
  std::vector<PairSet> sets;
  const auto builtin = [&](const std::string& name, const std::string& folder,
                           io::InputFormat format, int step) {
    if (settings.set != "all" && settings.set != name) return;
    const std::string path = settings.shared + "/data/" + folder;
    if (!std::filesystem::exists(path)) {
      std::printf("bench_matchers: skipped %s: %s is absent\n", name.c_str(), path.c_str());
      return;
    }
    sets.push_back(bench::sequence_pairs(name, path, format, step));
  };
  if (settings.pairs_file.empty() || set_given) {
    builtin("kitti", "kitti", io::InputFormat::kitti, 10);  // 10 Hz: 1 s apart
    builtin("tum", "tum", io::InputFormat::tum, 1);         // the frames are ~1 s apart
  }
  if (!settings.pairs_file.empty())
    sets.push_back(bench::superglue_pairs(settings.pairs_file, settings.images_dir));
  for (PairSet& set : sets)
    if (settings.limit > 0 && set.pairs.size() > static_cast<std::size_t>(settings.limit))
      set.pairs.resize(settings.limit);
  return sets;
}

// name=path entries of --weights, checked against the matchers that run.
std::map<std::string, std::string> weights_by_matcher(const Settings& settings) {
  std::map<std::string, std::string> weights;
  for (const std::string& entry : settings.weights) {
    const std::size_t equals = entry.find('=');
    if (equals == std::string::npos || equals == 0 || equals + 1 == entry.size())
      throw InputError("--weights", "expected name=path, got '" + entry + "'");
    const std::string name = entry.substr(0, equals);
    if (std::find(settings.matchers.begin(), settings.matchers.end(), name) ==
        settings.matchers.end())
      throw InputError("--weights", "matcher '" + name + "' is not among --matchers");
    weights[name] = entry.substr(equals + 1);
  }
  return weights;
}

// sift first (the baseline of every table), then the others in the order given, once each.
std::vector<std::string> with_sift_first(const std::vector<std::string>& names) {
  std::vector<std::string> ordered = {"sift"};
  for (const std::string& name : names)
    if (std::find(ordered.begin(), ordered.end(), name) == ordered.end()) ordered.push_back(name);
  return ordered;
}

int run(Settings settings, bool set_given) {
  if (!settings.pairs_file.empty() && settings.images_dir.empty())
    throw InputError("--pairs", "needs --images, the folder the pair list's names are in");
  const std::vector<Estimator> estimators =
      make_estimators(settings.estimator, settings.pose, settings.methods, settings.sample_limits);
  settings.matchers = with_sift_first(settings.matchers);
  const std::map<std::string, std::string> weights = weights_by_matcher(settings);
  configure_threads(settings.threads);
  const bool reuse = keep_freed_memory_for_reuse();
  const std::vector<PairSet> sets = load_sets(settings, set_given);
  if (sets.empty()) return 0;
  // All made (and their weights loaded) before any runs, so that a bad name or file stops the
  // benchmark at once.
  std::vector<std::unique_ptr<Matcher>> matchers;
  for (const std::string& name : settings.matchers) {
    MatcherOptions options = settings.matcher;
    if (weights.count(name)) options.weights = weights.at(name);
    matchers.push_back(make_matcher(name, options));
  }

  std::printf(
      "threads %d (cv::getNumThreads %d), freed memory kept for reuse: %s\n"
      "pose: %s (best-match limits %s), threshold %.2f px, prob %.5f, max %d iterations; the "
      "pipeline estimator: "
      "polish %s, min %d confident matches (confidence >= %.2f), stationary test; plain: "
      "findEssentialMat + recoverPose alone\n",
      settings.threads, cv::getNumThreads(), reuse ? "yes" : "no",
      nlohmann::json(settings.methods).dump().c_str(),
      nlohmann::json(settings.sample_limits).dump().c_str(), settings.pose.ransac.threshold_px,
      settings.pose.ransac.prob, settings.pose.ransac.max_iterations,
      settings.pose.polish.enabled ? "on" : "off", settings.pose.min_confident_matches,
      settings.pose.min_confidence);
  std::printf("load average before: %s\n", load_average().c_str());
  std::fflush(stdout);

  // tables[set][estimator]: one row per matcher, sift first.
  std::vector<std::vector<std::vector<Summary>>> tables(
      sets.size(), std::vector<std::vector<Summary>>(estimators.size()));
  for (std::size_t m = 0; m < matchers.size(); ++m) {
    const std::string& name = settings.matchers[m];
    for (std::size_t s = 0; s < sets.size(); ++s) {
      const auto start = Clock::now();
      std::vector<std::vector<PairRecord>> records;
      try {
        records =
            run_pairs(*matchers[m], sets[s], estimators, settings.per_pair, settings.shuffle_seed);
      } catch (const InputError& e) {  // e.g. an image size the model does not take
        std::printf("bench_matchers: %s skipped on %s: %s\n", name.c_str(), sets[s].name.c_str(),
                    e.what());
        continue;
      }
      for (std::size_t e = 0; e < estimators.size(); ++e)
        tables[s][e].push_back(summarise(name, estimators[e].name, std::move(records[e])));
      std::fprintf(stderr, "bench_matchers: %s on %s: %.0f s\n", name.c_str(), sets[s].name.c_str(),
                   ms_since(start) / 1000);
    }
  }
  for (std::size_t s = 0; s < sets.size(); ++s)
    for (const std::vector<Summary>& rows : tables[s]) print_table(sets[s], rows);
  std::printf(
      "\nPython: the original models on the same pairs (issue 7) with findEssentialMat + "
      "recoverPose alone, as the plain estimator\nload average after: %s\n",
      load_average().c_str());

  if (!settings.json.empty()) {
    nlohmann::json out = {{"threads", settings.threads},
                          {"shuffle_seed", settings.shuffle_seed},
                          {"pose",
                           {{"methods", settings.methods},
                            {"max_sample_matches", settings.sample_limits},
                            {"threshold_px", settings.pose.ransac.threshold_px},
                            {"prob", settings.pose.ransac.prob},
                            {"polish", settings.pose.polish.enabled}}},
                          {"sets", nlohmann::json::array()}};
    for (std::size_t s = 0; s < sets.size(); ++s) {
      nlohmann::json matchers = nlohmann::json::array();
      for (const std::vector<Summary>& rows : tables[s])
        for (const Summary& summary : rows) matchers.push_back(to_json(summary));
      out["sets"].push_back({{"name", sets[s].name},
                             {"description", sets[s].description},
                             {"pair_count", sets[s].pairs.size()},
                             {"mean_step_m", sets[s].mean_step_m()},
                             {"matchers", matchers}});
    }
    std::ofstream file(settings.json);
    if (!(file << out.dump(1) << '\n')) throw InputError(settings.json, "cannot be written");
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Settings settings;
  CLI::App app{
      "Relative-pose accuracy (AUC@5/10/20, SuperGlue/LoFTR protocol) and speed of "
      "every matcher on real pairs, side by side with sift"};
  app.add_option("--matchers", settings.matchers, "matchers to compare (sift always runs)")
      ->delimiter(',');
  CLI::Option* set_option =
      app.add_option("--set", settings.set, "built-in pairs: kitti, tum or all")
          ->check(CLI::IsMember({"kitti", "tum", "all"}));
  app.add_option("--pairs", settings.pairs_file,
                 "a SuperGlue pair list: name0 name1 rot0 rot1 K0 K1 T_0to1 per line (then only "
                 "this list runs, unless --set is given too)");
  app.add_option("--images", settings.images_dir, "the folder of the pair list's images");
  app.add_option("--shared", settings.shared, "the shared data folder (data/kitti, data/tum)");
  app.add_option("--limit", settings.limit, "only the first N pairs of each set (0: all)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--threads", settings.threads, "OpenCV, BLAS and LibTorch threads")
      ->check(CLI::PositiveNumber);
  app.add_option("--weights", settings.weights, "name=path: a learned matcher's weights file")
      ->delimiter(',');
  app.add_option("--device", settings.matcher.device, "learned matchers: cpu or cuda");
  app.add_option("--max-features", settings.matcher.max_features, "0: each matcher's default");
  app.add_option("--ratio", settings.matcher.ratio,
                 "sparse matchers: Lowe's ratio test limit (more matches, more of them wrong, "
                 "as it rises)");
  CLI::Option* no_refine = app.add_flag(
      "--no-refine", "loftr-coarse: matches at the cell centres, without the sub-pixel tracking");
  app.add_option("--method", settings.methods,
                 "robust methods to compare (ransac, magsac, gc-ransac, prosac), each an estimator")
      ->delimiter(',');
  app.add_option("--max-sample-matches", settings.sample_limits,
                 "limits on the most confident matches the robust estimator gets (0: all), each "
                 "an estimator with every method")
      ->delimiter(',');
  app.add_option("--threshold", settings.pose.ransac.threshold_px, "RANSAC threshold, px");
  app.add_option("--prob", settings.pose.ransac.prob, "RANSAC confidence");
  app.add_option("--estimator", settings.estimator,
                 "pipeline (estimate_two_view as configured), plain (findEssentialMat + "
                 "recoverPose alone, as the Python reference) or both")
      ->check(CLI::IsMember({"pipeline", "plain", "both"}));
  app.add_flag("--per-pair", settings.per_pair, "print a line per pair");
  app.add_option("--shuffle", settings.shuffle_seed,
                 "shuffle each pair's matches with this seed before estimating (-1: as matched)");
  app.add_option("--json", settings.json, "write the summaries and every pair's numbers here");
  return bench::run_main("bench_matchers", app, argc, argv, [&] {
    settings.matcher.refine = no_refine->count() == 0;
    return run(settings, set_option->count() > 0);
  });
}
