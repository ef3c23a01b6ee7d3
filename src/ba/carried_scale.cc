#include "ba/carried_scale.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "core/error.h"
#include "core/median.h"

namespace matchloc {

void CarriedScaleOptions::validate() const {
  if (min_points < 1) throw InputError("carried_scale.min_points", "must be at least 1");
  if (!(max_standard_error > 0))
    throw InputError("carried_scale.max_standard_error", "must be positive");
  triangulation.validate();
}

std::optional<CarriedScale> carried_scale(const std::vector<Match>& earlier_matches,
                                          const MeasuredGeometry& earlier,
                                          const std::vector<Match>& later_matches,
                                          const MeasuredGeometry& later, const Camera& camera,
                                          const CarriedScaleOptions& options) {
  options.validate();
  if (earlier.model != GeometryModel::essential || later.model != GeometryModel::essential)
    return std::nullopt;
  // Depth in f1 of each feature of f1 that the earlier pair triangulated (its camera b).
  std::unordered_map<int, double> earlier_depth;
  for (const TriangulatedMatch& t :
       triangulate_inliers(earlier_matches, earlier, camera, options.triangulation)) {
    const int feature = earlier_matches[static_cast<std::size_t>(t.match)].index_b;
    if (feature == Match::kNoFeature) return std::nullopt;
    earlier_depth[feature] = (earlier.R * t.point + earlier.direction.normalized()).z();
  }
  std::vector<double> ratios;
  for (const TriangulatedMatch& t :
       triangulate_inliers(later_matches, later, camera, options.triangulation)) {
    const int feature = later_matches[static_cast<std::size_t>(t.match)].index_a;
    if (feature == Match::kNoFeature) return std::nullopt;
    const auto it = earlier_depth.find(feature);
    // Depth in f1: earlier units = ratio * later units, so ratio = earlier depth / later depth.
    if (it != earlier_depth.end()) ratios.push_back(it->second / t.point.z());
  }
  CarriedScale result;
  result.points = static_cast<int>(ratios.size());
  if (ratios.empty()) return result;
  const double median = median_of(ratios);
  std::vector<double> deviations;
  for (double r : ratios) deviations.push_back(std::abs(r - median));
  result.spread = 1.4826 * median_of(deviations) / median;
  result.standard_error = result.spread / std::sqrt(static_cast<double>(ratios.size()));
  result.ratio = median;
  result.confident = result.points >= options.min_points &&
                     result.standard_error <= options.max_standard_error && median > 0 &&
                     std::isfinite(median);
  return result;
}

}  // namespace matchloc
