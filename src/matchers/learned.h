// Internal to matchers/: what crosses from libmatchloc_learned.so, the shared library holding the
// learned models of deep/ and LibTorch, to the program that opens it at the first use of a
// learned name (learned_loader.h). The library and the program come from the same build, same
// compiler and same standard library, so C++ types cross as they are; this header is plain C++.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "matchers/factory.h"

namespace matchloc::learned {

// Models of one kind by name, in the order users see them.
template <class Model, class Options = MatcherOptions>
using Factories =
    std::vector<std::pair<std::string, std::function<std::unique_ptr<Model>(const Options&)>>>;

// Bumped whenever Registry changes; checked, with the sizes, when the library is opened.
inline constexpr int kAbiVersion = 2;

// Everything the library offers. A new kind of model (a depth estimator, the stage-2 refiner)
// is one more Factories<...> member here, filled in learned.cc.
struct Registry {
  int abi_version = kAbiVersion;
  std::size_t registry_size = sizeof(Registry);
  std::size_t options_size = sizeof(MatcherOptions);
  void (*set_threads)(int) = nullptr;  // LibTorch's intra-op threads
  Factories<Matcher> matchers;
  Factories<FlowEstimator> flow_estimators;
  Factories<MonocularDepth> depth_models;
};

// The library's one exported symbol: a registry that lives as long as the process.
inline constexpr const char* kEntryPoint = "matchloc_learned_registry";
using EntryPoint = const Registry* (*)();

}  // namespace matchloc::learned
