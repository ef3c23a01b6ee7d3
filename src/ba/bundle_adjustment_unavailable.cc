// The bundle adjustment of a build without Ceres (MATCHLOC_WITH_CERES=OFF).
#include <stdexcept>

#include "ba/bundle_adjustment.h"

namespace matchloc {

bool bundle_adjustment_available() { return false; }

BundleAdjustmentSummary adjust_bundle(BundleProblem&, const BundleAdjustmentOptions&) {
  throw std::logic_error("adjust_bundle: this build has no Ceres (MATCHLOC_WITH_CERES=OFF)");
}

}  // namespace matchloc
