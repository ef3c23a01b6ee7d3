#include "stage2/augment/augment.h"

#include "stage2/augment/option_checks.h"

namespace matchloc::stage2 {

void AugmentOptions::validate() const {
  checks::probability(mirror_probability, "mirror_probability");
  checks::probability(rotation_probability, "rotation_probability");
  rotation.validate();
  photometric.validate();
}

void augment(PairSample& sample, const AugmentOptions& options, std::mt19937& rng) {
  options.validate();
  std::uniform_real_distribution<double> unit(0, 1);
  if (unit(rng) < options.rotation_probability) rotate_second_camera(sample, options.rotation, rng);
  if (unit(rng) < options.mirror_probability) mirror(sample);
  if (options.photometric_enabled) photometric(sample, options.photometric, rng);
}

}  // namespace matchloc::stage2
