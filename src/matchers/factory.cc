#include "matchers/factory.h"

#include <functional>
#include <utility>

#include "core/error.h"
#include "matchers/learned_loader.h"
#include "matching/dis_matcher.h"
#include "matching/sparse_matcher.h"
#include "matching/threads.h"

namespace matchloc {
namespace {

using Factory = std::function<std::unique_ptr<Matcher>(const MatcherOptions&)>;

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

// In the order users see them, the default first. The learned ones come after them, from
// libmatchloc_learned.so (matchers/learned_loader.h).
const std::vector<std::pair<std::string, Factory>>& classical_factories() {
  static const std::vector<std::pair<std::string, Factory>> classical = {
      {"sift",
       [](const MatcherOptions& o) {
         return sparse("sift", {cv::SIFT::create(feature_count(o, 8000))}, o);
       }},
      {"orb", [](const MatcherOptions& o) { return sparse("orb", orb_detection(o), o); }},
      {"akaze", [](const MatcherOptions& o) { return sparse("akaze", {cv::AKAZE::create()}, o); }},
      {"dis",
       [](const MatcherOptions& o) {
         return std::make_unique<DisMatcher>(o.dense_grid_step, o.fb_tolerance_px);
       }},
  };
  return classical;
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
  for (const auto& entry : classical_factories()) names.push_back(entry.first);
  for (const std::string& name : learned::matcher_names()) names.push_back(name);
  return names;
}

std::unique_ptr<Matcher> make_matcher(const std::string& name, const MatcherOptions& options) {
  for (const auto& [known_name, factory] : classical_factories()) {
    if (known_name != name) continue;
    validate(options);
    return factory(options);
  }
  if (learned::is_learned_matcher(name)) {
    validate(options);
    for (const auto& [known_name, factory] : learned::registry("--matcher", name).matchers)
      if (known_name == name) return factory(options);
  }
  std::string known;
  for (const std::string& n : matcher_names()) known += (known.empty() ? "" : ", ") + n;
  throw InputError("--matcher", "unknown matcher '" + name + "' (known: " + known + ")");
}

std::vector<std::string> flow_estimator_names() { return learned::flow_estimator_names(); }

std::unique_ptr<FlowEstimator> make_flow_estimator(const std::string& name,
                                                   const MatcherOptions& options) {
  validate(options);
  if (learned::is_learned_flow_estimator(name)) {
    for (const auto& [known_name, factory] : learned::registry("--flow", name).flow_estimators)
      if (known_name == name) return factory(options);
  }
  std::string known;
  for (const std::string& n : flow_estimator_names()) known += (known.empty() ? "" : ", ") + n;
  throw InputError("--flow", "unknown flow estimator '" + name + "' (known: " +
                                 (known.empty() ? "none: built without LibTorch" : known) + ")");
}

std::vector<std::string> monocular_depth_names() { return learned::depth_model_names(); }
bool is_monocular_depth_model(const std::string& name) {
  return learned::is_learned_depth_model(name);
}

std::unique_ptr<MonocularDepth> make_monocular_depth(const std::string& name,
                                                     const MatcherOptions& options) {
  validate(options);
  if (learned::is_learned_depth_model(name)) {
    for (const auto& [known_name, factory] : learned::registry("--depth", name).depth_models)
      if (known_name == name) return factory(options);
  }
  std::string known;
  for (const std::string& n : monocular_depth_names()) known += (known.empty() ? "" : ", ") + n;
  throw InputError("--depth", "unknown depth model '" + name + "' (known: " +
                                  (known.empty() ? "none: built without LibTorch" : known) + ")");
}

bool learned_library_loaded() { return learned::loaded(); }

void configure_threads(int threads) {
  set_thread_count(threads);
  learned::set_threads(threads);
}

}  // namespace matchloc
