// The learned models' side of libmatchloc_learned.so: its one exported function hands out the
// factories of deep/'s matchers and flow by name (matchers/learned.h). Built only with LibTorch,
// and linked into the library only, never into the program.
#include "matchers/learned.h"

#include <cstdlib>
#include <filesystem>
#include <iostream>

#include "core/error.h"
#include "deep/aliked/aliked.h"
#include "deep/loftr/loftr.h"
#include "deep/midas/midas.h"
#include "deep/raft/raft.h"
#include "deep/runtime.h"
#include "deep/xfeat/xfeat.h"

namespace matchloc::learned {
namespace {

// Where a model's default files are looked for: $MATCHLOC_MODELS, then the models folder of the
// shared data this build was configured with.
std::vector<std::filesystem::path> model_folders() {
  std::vector<std::filesystem::path> folders;
  if (const char* env = std::getenv("MATCHLOC_MODELS")) folders.emplace_back(env);
  folders.emplace_back(MATCHLOC_DEFAULT_MODELS_DIR);
  return folders;
}

// options.weights when given, else the first of `candidates` (paths relative to a models
// folder) that exists. `fallback_note`: said on stderr when the found file is not the first
// candidate (e.g. random weights standing in for the official ones).
std::string weights_for(const std::string& matcher, const MatcherOptions& options,
                        const std::vector<std::string>& candidates,
                        const std::string& fallback_note = "") {
  if (!options.weights.empty()) return options.weights;
  std::string tried;
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    for (const auto& folder : model_folders()) {
      const auto path = folder / candidates[i];
      if (std::filesystem::exists(path)) {
        if (i > 0 && !fallback_note.empty())
          std::cerr << "matchloc: warning: " << matcher << " uses " << path.string() << ": "
                    << fallback_note << "\n";
        return path.string();
      }
      tried += (tried.empty() ? "" : ", ") + path.string();
    }
  }
  throw InputError("--weights", "no weights for " + matcher + ": pass --weights FILE (looked for " +
                                    tried + "; set MATCHLOC_MODELS to a folder of models)");
}

std::unique_ptr<Matcher> loftr(deep::LoftrVariant variant, const std::string& name,
                               const std::vector<std::string>& fallbacks, const std::string& note,
                               const MatcherOptions& o) {
  deep::LoftrOptions options;
  options.variant = variant;
  std::vector<std::string> candidates = {deep::default_loftr_weights(variant)};
  candidates.insert(candidates.end(), fallbacks.begin(), fallbacks.end());
  options.weights = weights_for(name, o, candidates, note);
  options.device = o.device;
  options.refine = o.refine;
  return deep::make_loftr_matcher(options);
}

std::unique_ptr<Matcher> aliked(const std::string& variant, const MatcherOptions& o) {
  deep::AlikedOptions options;
  options.variant = variant;
  options.weights = weights_for("aliked-" + variant, o,
                                {"aliked-" + variant + "/aliked-" + variant + ".safetensors"});
  options.device = o.device;
  if (o.max_features > 0) options.max_keypoints = o.max_features;
  return deep::make_aliked_matcher(options);
}

deep::XFeatOptions xfeat_options(const std::string& matcher, const std::string& file,
                                 const MatcherOptions& o) {
  deep::XFeatOptions options;
  options.weights = weights_for(matcher, o, {"xfeat/" + file});
  options.device = o.device;
  if (o.max_features > 0) options.top_k = o.max_features;
  return options;
}

const char* const kRandomRaft =
    "seeded random weights, for checking the port only: the flow is meaningless; convert the "
    "official raft-small.pth with tools/convert_weights.py";

deep::RaftOptions raft_options(const MatcherOptions& o) {
  deep::RaftOptions options;
  options.weights = weights_for(
      "raft", o,
      {"raft-small/raft-small.safetensors", "raft-small/raft_small_random_q8.safetensors"},
      kRandomRaft);
  options.device = o.device;
  options.iterations = o.flow_iterations;
  return options;
}

class MidasModel final : public MonocularDepth {
 public:
  explicit MidasModel(const MatcherOptions& o)
      : midas_(weights_for("midas", o,
                           {"midas-small/midas_v21_small_256.safetensors",
                            "midas-small-random/midas_v21_small_256_random_q8.safetensors"},
                           "seeded random weights, for checking the port only: its depth is "
                           "meaningless; convert the official midas_v21_small_256.pt with "
                           "tools/convert_weights.py"),
               o.device) {}
  std::string name() const override { return "midas"; }
  cv::Mat inverse_depth(const cv::Mat& image) const override { return midas_.estimate(image); }

 private:
  deep::MidasDepth midas_;
};

Registry make_registry() {
  Registry registry;
  registry.set_threads = &deep::set_torch_threads;
  registry.matchers = {
      {"xfeat",
       [](const MatcherOptions& o) {
         return deep::make_xfeat_matcher(xfeat_options("xfeat", "xfeat.safetensors", o));
       }},
      {"xfeat-onnx",
       [](const MatcherOptions& o) {
         return deep::make_xfeat_onnx_matcher(xfeat_options("xfeat-onnx", "xfeat.onnx", o));
       }},
      {"loftr-coarse",
       [](const MatcherOptions& o) {
         return loftr(deep::LoftrVariant::coarse, "loftr-coarse", {}, "", o);
       }},
      {"loftr",
       [](const MatcherOptions& o) {
         return loftr(deep::LoftrVariant::full, "loftr",
                      {"loftr-outdoor-random/loftr_outdoor_random_q8.safetensors"},
                      "seeded random weights, for checking the port only: its matches are "
                      "meaningless; convert the official outdoor_ds.ckpt with "
                      "tools/convert_weights.py",
                      o);
       }},
      {"aliked", [](const MatcherOptions& o) { return aliked("t16", o); }},
      {"aliked-t16", [](const MatcherOptions& o) { return aliked("t16", o); }},
      {"aliked-n16", [](const MatcherOptions& o) { return aliked("n16", o); }},
      {"raft",
       [](const MatcherOptions& o) -> std::unique_ptr<Matcher> {
         return deep::make_raft_matcher(raft_options(o), o.dense_grid_step, o.fb_tolerance_px);
       }},
  };
  registry.flow_estimators = {
      {"raft", [](const MatcherOptions& o) { return deep::make_raft_flow(raft_options(o)); }},
  };
  registry.depth_models = {
      {"midas",
       [](const MatcherOptions& o) -> std::unique_ptr<MonocularDepth> {
         return std::make_unique<MidasModel>(o);
       }},
  };
  return registry;
}

}  // namespace
}  // namespace matchloc::learned

// The one symbol the library exports (it is built with hidden visibility): see learned.h.
extern "C" __attribute__((visibility("default"))) const matchloc::learned::Registry*
matchloc_learned_registry() {
  static const matchloc::learned::Registry registry = matchloc::learned::make_registry();
  return &registry;
}
