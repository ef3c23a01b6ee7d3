#include "matchers/learned_loader.h"

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <system_error>

#include "core/error.h"
#include "core/module_file.h"

#ifdef MATCHLOC_WITH_TORCH
#include <dlfcn.h>
#endif

namespace matchloc::learned {
namespace {

namespace fs = std::filesystem;

// What libmatchloc_learned.so offers (learned.cc), in the same order.
const std::vector<std::string> kMatchers = {"xfeat",  "xfeat-onnx", "loftr-coarse", "loftr",
                                            "aliked", "aliked-t16", "aliked-n16",   "raft"};
const std::vector<std::string> kFlowEstimators = {"raft"};
const std::vector<std::string> kDepthModels = {"midas"};

std::atomic<const Registry*> opened{nullptr};
std::atomic<int> thread_count{0};

#ifdef MATCHLOC_WITH_TORCH

void* library_handle = nullptr;  // set once, before `opened`

std::string joined(const std::vector<std::string>& names) {
  std::string all;
  for (const std::string& n : names) all += (all.empty() ? "" : ", ") + n;
  return all;
}

template <class Factories>
std::vector<std::string> names_of(const Factories& factories) {
  std::vector<std::string> names;
  for (const auto& entry : factories) names.push_back(entry.first);
  return names;
}

// $MATCHLOC_LEARNED_LIB, else ../lib/ beside the executable, else where this build put it.
fs::path library_file(const std::string& where, const std::string& name) {
  return find_module_file("MATCHLOC_LEARNED_LIB", MATCHLOC_LEARNED_LIB_NAME,
                          MATCHLOC_LEARNED_LIB_BUILD_PATH, where, name + " (the learned models)");
}

const Registry* open_library(const std::string& where, const std::string& name) {
  const fs::path file = library_file(where, name);
  // libgomp, loaded with LibTorch, reads the policy once: idle workers then sleep instead of
  // spinning on a core that another thread needs.
  ::setenv("OMP_WAIT_POLICY", "PASSIVE", /*overwrite=*/0);
  ::dlerror();
  // Never closed: the models it makes live until the program ends.
  void* handle = ::dlopen(file.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (handle == nullptr) {
    const char* why = ::dlerror();
    throw InputError(file.string(),
                     std::string("cannot be loaded: ") + (why != nullptr ? why : "unknown error"));
  }
  const auto entry = reinterpret_cast<EntryPoint>(::dlsym(handle, kEntryPoint));
  if (entry == nullptr)
    throw InputError(file.string(), std::string("has no ") + kEntryPoint +
                                        ": not a matchloc learned-model library");
  const Registry* registry = entry();
  if (registry == nullptr || registry->abi_version != kAbiVersion ||
      registry->registry_size != sizeof(Registry) ||
      registry->options_size != sizeof(MatcherOptions))
    throw InputError(file.string(),
                     "comes from another build of matchloc: rebuild it with this one");
  if (names_of(registry->matchers) != kMatchers ||
      names_of(registry->flow_estimators) != kFlowEstimators ||
      names_of(registry->depth_models) != kDepthModels)
    throw InputError(file.string(), "offers the matchers " + joined(names_of(registry->matchers)) +
                                        " and flow " + joined(names_of(registry->flow_estimators)) +
                                        ", this matchloc expects " + joined(kMatchers) + " and " +
                                        joined(kFlowEstimators) + ": rebuild it with this one");
  if (const int threads = thread_count.load(); threads > 0) registry->set_threads(threads);
  library_handle = handle;
  return registry;
}

#endif

// `names` where built with LibTorch, none without.
const std::vector<std::string>& if_built(const std::vector<std::string>& names) {
#ifdef MATCHLOC_WITH_TORCH
  return names;
#else
  static const std::vector<std::string> none;
  (void)names;
  return none;
#endif
}

bool contains(const std::vector<std::string>& names, const std::string& name) {
  return std::find(names.begin(), names.end(), name) != names.end();
}

}  // namespace

const std::vector<std::string>& matcher_names() { return if_built(kMatchers); }
const std::vector<std::string>& flow_estimator_names() { return if_built(kFlowEstimators); }
const std::vector<std::string>& depth_model_names() { return if_built(kDepthModels); }
bool is_learned_matcher(const std::string& name) { return contains(kMatchers, name); }
bool is_learned_flow_estimator(const std::string& name) { return contains(kFlowEstimators, name); }
bool is_learned_depth_model(const std::string& name) { return contains(kDepthModels, name); }

const Registry& registry(const std::string& where, const std::string& name) {
  if (const Registry* registry = opened.load()) return *registry;
#ifdef MATCHLOC_WITH_TORCH
  static std::mutex mutex;
  const std::lock_guard<std::mutex> lock(mutex);
  if (const Registry* registry = opened.load()) return *registry;
  const Registry* registry = open_library(where, name);
  opened.store(registry);
  return *registry;
#else
  throw InputError(where, name +
                              " needs LibTorch: this matchloc was built with "
                              "-DMATCHLOC_WITH_TORCH=OFF");
#endif
}

bool loaded() { return opened.load() != nullptr; }

void* entry_point(const char* symbol, const std::string& where, const std::string& name) {
  registry(where, name);  // opens the library, or says why it cannot
#ifdef MATCHLOC_WITH_TORCH
  if (void* entry = ::dlsym(library_handle, symbol)) return entry;
#endif
  throw InputError(where, name + " is missing from the learned-model library (no " +
                              std::string(symbol) + "): rebuild it with this matchloc");
}

void set_threads(int threads) {
  thread_count.store(threads);
  if (const Registry* registry = opened.load()) registry->set_threads(threads);
}

}  // namespace matchloc::learned
