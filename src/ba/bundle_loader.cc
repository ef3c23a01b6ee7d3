// The bundle adjustment's public entry (bundle_adjustment.h): the options and the problem
// checked here, the Ceres code in libmatchloc_bundle.so, opened at the first adjustment
// (bundle_module.h says why); a build without Ceres has no module and says so.
#include <stdexcept>
#include <string>

#include "ba/bundle_adjustment.h"
#include "ba/bundle_module.h"
#include "core/error.h"

#ifdef MATCHLOC_WITH_CERES
#include <dlfcn.h>

#include "core/module_file.h"
#endif

namespace matchloc {
namespace {

#ifdef MATCHLOC_WITH_CERES
// $MATCHLOC_BUNDLE_LIB, else ../lib/ beside the executable, else where this build put it (the
// tests); opened once, never closed.
const bundle_module::Entry& module_entry() {
  static const bundle_module::Entry* entry = [] {
    const std::string file =
        find_module_file("MATCHLOC_BUNDLE_LIB", MATCHLOC_BUNDLE_LIB_NAME,
                         MATCHLOC_BUNDLE_LIB_BUILD_PATH, "--ba", "bundle adjustment")
            .string();
    void* handle = ::dlopen(file.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (handle == nullptr) throw InputError(file, std::string("cannot be loaded: ") + ::dlerror());
    const auto entry_point =
        reinterpret_cast<bundle_module::EntryPoint>(::dlsym(handle, bundle_module::kEntryPoint));
    if (entry_point == nullptr)
      throw InputError(file, std::string("has no ") + bundle_module::kEntryPoint +
                                 ": not matchloc's bundle adjustment");
    const bundle_module::Entry* found = entry_point();
    if (found == nullptr || found->abi_version != bundle_module::kAbiVersion ||
        found->problem_size != sizeof(BundleProblem) ||
        found->options_size != sizeof(BundleAdjustmentOptions) || found->adjust == nullptr)
      throw InputError(file, "comes from another build of matchloc: rebuild it with this one");
    return found;
  }();
  return *entry;
}
#endif

}  // namespace

bool bundle_adjustment_available() {
#ifdef MATCHLOC_WITH_CERES
  return true;
#else
  return false;
#endif
}

void BundleAdjustmentOptions::validate() const {
  if (!(loss_px > 0)) throw InputError("ba.loss_px", "must be positive");
  if (max_iterations < 1) throw InputError("ba.max_iterations", "must be at least 1");
  if (max_points < 1) throw InputError("ba.max_points", "must be at least 1");
  if (!(length_sigma > 0) || !(min_length_sigma_m > 0))
    throw InputError("ba.length_sigma", "the length prior's sigmas must be positive");
  if (threads < 1) throw InputError("--threads", "bundle adjustment needs at least 1 thread");
}

BundleAdjustmentSummary adjust_bundle(BundleProblem& problem,
                                      const BundleAdjustmentOptions& options) {
  options.validate();
  const std::size_t frames = problem.camera_from_world.size();
  const auto check_frame = [&](std::size_t frame, const char* what) {
    if (frame >= frames)
      throw std::invalid_argument(std::string("adjust_bundle: ") + what + " names frame " +
                                  std::to_string(frame) + " of " + std::to_string(frames));
  };
  for (const Track& track : problem.tracks)
    for (const TrackObservation& obs : track.observations) check_frame(obs.frame, "a track");
  for (const RelativePosePrior& prior : problem.relative_priors)
    check_frame(prior.from + 1, "a relative prior");
  for (const LengthPrior& prior : problem.length_priors) check_frame(prior.from + 1, "a length");
#ifdef MATCHLOC_WITH_CERES
  return module_entry().adjust(problem, options);
#else
  throw std::logic_error("adjust_bundle: this build has no Ceres (MATCHLOC_WITH_CERES=OFF)");
#endif
}

}  // namespace matchloc
