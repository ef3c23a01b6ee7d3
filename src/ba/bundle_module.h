// ba: the entry point of libmatchloc_bundle.so, the module that holds the bundle adjustment's
// Ceres code. A module because Ceres brings glog, gflags, SuiteSparse, LAPACK, OpenBLAS and
// libgomp: the program opens it at the first adjustment only (bundle_loader.cc), so that runs
// without --ba start without them.
#pragma once

#include <cstddef>

#include "ba/bundle_adjustment.h"

namespace matchloc::bundle_module {

constexpr int kAbiVersion = 1;
constexpr const char* kEntryPoint = "matchloc_bundle_entry";

struct Entry {
  int abi_version = kAbiVersion;
  std::size_t problem_size = sizeof(BundleProblem);
  std::size_t options_size = sizeof(BundleAdjustmentOptions);
  // The options are valid and every frame a track or prior names is in the problem.
  BundleAdjustmentSummary (*adjust)(BundleProblem&, const BundleAdjustmentOptions&) = nullptr;
};

using EntryPoint = const Entry* (*)();

}  // namespace matchloc::bundle_module
