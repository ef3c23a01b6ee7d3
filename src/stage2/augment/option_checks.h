// stage2/augment: the checks that the options' validate() share, each throwing InputError that
// names the option ("augment: rotation.max_degrees must ...").
#pragma once

#include <cmath>
#include <string>

#include "core/error.h"

namespace matchloc::stage2::checks {

inline const char* kWhere = "augment";

inline void finite(double value, const std::string& name) {
  if (!std::isfinite(value)) throw InputError(kWhere, name + " must be finite");
}

inline void probability(double value, const std::string& name) {
  finite(value, name);
  if (value < 0 || value > 1) throw InputError(kWhere, name + " must be a probability in [0, 1]");
}

// lo <= min <= max <= hi, all finite.
inline void range(double min, double max, double lo, double hi, const std::string& name) {
  finite(min, name + ".min");
  finite(max, name + ".max");
  if (min > max) throw InputError(kWhere, name + ".min must not exceed " + name + ".max");
  if (min < lo || max > hi)
    throw InputError(
        kWhere, name + " must lie within [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
}

}  // namespace matchloc::stage2::checks
