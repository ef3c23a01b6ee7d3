// ba: the scale of a pair relative to the pair before it, from the points that both see. Pairs
// (f0, f1) and (f1, f2) share frame f1: a feature of f1 matched in both pairs is one 3-D point,
// whose depth in f1 each pair triangulates in its own baseline units; their ratio carries the
// earlier pair's metric scale over to the later one where the road is not seen.
#pragma once

#include <optional>
#include <vector>

#include "core/camera.h"
#include "matching/matcher.h"
#include "pose/triangulation.h"
#include "pose/two_view.h"

namespace matchloc {

struct CarriedScaleOptions {
  int min_points = 10;               // features of the shared frame triangulated by both pairs
  double max_standard_error = 0.03;  // of the median ratio, relative to it
  TriangulationOptions triangulation{2.0, 1.0};
  void validate() const;
};

struct CarriedScale {
  // |t_later| / |t_earlier|: the later pair's baseline in units of the earlier one's.
  double ratio = 0;
  int points = 0;             // shared points triangulated by both pairs
  double spread = 0;          // robust relative spread of their ratios (1.4826 MAD / median)
  double standard_error = 0;  // of the ratio, relative: spread / sqrt(points)
  bool confident = false;
};

// earlier: f0 -> f1 (its matches' index_b are features of f1); later: f1 -> f2 (index_a).
// Nothing when either geometry is not an essential one or the matches carry no feature indices
// (dense matchers). Throws InputError for options out of range.
std::optional<CarriedScale> carried_scale(const std::vector<Match>& earlier_matches,
                                          const MeasuredGeometry& earlier,
                                          const std::vector<Match>& later_matches,
                                          const MeasuredGeometry& later, const Camera& camera,
                                          const CarriedScaleOptions& options = {});

}  // namespace matchloc
