#include <functional>
#include <utility>

#include "core/error.h"
#include "matchers/learned.h"
#ifdef MATCHLOC_WITH_TORCH
#include "deep/runtime.h"
#endif
#include "matchers/factory.h"
#include "matching/dis_matcher.h"
#include "matching/sparse_matcher.h"
#include "matching/threads.h"

namespace matchloc {
namespace {

using Factory = MatcherFactory;

std::unique_ptr<Matcher> sparse(const std::string& name, Detection detection,
                                const MatcherOptions& options) {
  return std::make_unique<SparseMatcher>(name, std::move(detection),
                                         DescriptorMatchOptions{options.ratio, options.mutual});
}

int feature_count(const MatcherOptions& options, int fallback) {
  return options.max_features > 0 ? options.max_features : fallback;
}

// ORB ranks corners by Harris score, so its strongest keypoints pile up on foliage; turns at 1 Hz
// keep only one side of the image in view and fail without keypoints there. Detect three times
// as many and keep an even spread (32 px cells). 3000 keypoints keep the Hamming matching
// within the time budget.
Detection orb_detection(const MatcherOptions& options) {
  const int count = feature_count(options, 3000);
  return {cv::ORB::create(3 * count), count, 32};
}

// In the order users see them, the default first, the learned ones after the classical ones.
const std::vector<std::pair<std::string, Factory>>& factories() {
  static const std::vector<std::pair<std::string, Factory>> all = [] {
    std::vector<std::pair<std::string, Factory>> classical = {
        {"sift",
         [](const MatcherOptions& o) {
           return sparse("sift", {cv::SIFT::create(feature_count(o, 8000))}, o);
         }},
        {"orb", [](const MatcherOptions& o) { return sparse("orb", orb_detection(o), o); }},
        {"akaze",
         [](const MatcherOptions& o) { return sparse("akaze", {cv::AKAZE::create()}, o); }},
        {"dis",
         [](const MatcherOptions& o) {
           return std::make_unique<DisMatcher>(o.dense_grid_step, o.fb_tolerance_px);
         }},
    };
#ifdef MATCHLOC_WITH_TORCH
    for (auto& learned : learned_matcher_factories()) classical.push_back(std::move(learned));
#endif
    return classical;
  }();
  return all;
}

void validate(const MatcherOptions& options) {
  if (options.max_features < 0) throw InputError("matcher", "max_features must not be negative");
  if (!(options.ratio > 0.f && options.ratio <= 1.f))
    throw InputError("matcher", "the ratio test's ratio must be in (0, 1]");
  if (options.dense_grid_step < 1) throw InputError("matcher", "the grid step must be positive");
  if (!(options.fb_tolerance_px > 0.f))
    throw InputError("matcher", "the forward-backward tolerance must be positive");
  if (options.flow_iterations < 1)
    throw InputError("matcher", "the flow needs at least one iteration");
}

}  // namespace

std::vector<std::string> matcher_names() {
  std::vector<std::string> names;
  for (const auto& entry : factories()) names.push_back(entry.first);
  return names;
}

std::unique_ptr<Matcher> make_matcher(const std::string& name, const MatcherOptions& options) {
  for (const auto& [known_name, factory] : factories()) {
    if (known_name != name) continue;
    validate(options);
    return factory(options);
  }
  std::string known;
  for (const std::string& n : matcher_names()) known += (known.empty() ? "" : ", ") + n;
  throw InputError("--matcher", "unknown matcher '" + name + "' (known: " + known + ")");
}

std::vector<std::string> flow_estimator_names() {
#ifdef MATCHLOC_WITH_TORCH
  return {"raft"};
#else
  return {};
#endif
}

std::unique_ptr<FlowEstimator> make_flow_estimator(const std::string& name,
                                                   const MatcherOptions& options) {
  validate(options);
#ifdef MATCHLOC_WITH_TORCH
  if (auto flow = make_learned_flow(name, options)) return flow;
#endif
  std::string known;
  for (const std::string& n : flow_estimator_names()) known += (known.empty() ? "" : ", ") + n;
  throw InputError("--flow", "unknown flow estimator '" + name + "' (known: " +
                                 (known.empty() ? "none: built without LibTorch" : known) + ")");
}

void prefer_passive_thread_wait(char** argv) {
#ifdef MATCHLOC_WITH_TORCH
  deep::reexec_with_passive_openmp_wait(argv);
#else
  (void)argv;
#endif
}

void configure_threads(int threads) {
  set_thread_count(threads);
#ifdef MATCHLOC_WITH_TORCH
  deep::set_torch_threads(threads);
#endif
}

}  // namespace matchloc
