// stage2/augment: the training-time augmentation of one pair for the refiner, drawing which of
// the augmentations of geometric.h and photometric.h apply, reproducibly from a seeded rng.
#pragma once

#include <random>

#include "stage2/augment/geometric.h"
#include "stage2/augment/pair_sample.h"
#include "stage2/augment/photometric.h"

namespace matchloc::stage2 {

struct AugmentOptions {
  double mirror_probability = 0.5;
  double rotation_probability = 0.5;
  RotationOptions rotation;
  bool photometric_enabled = true;
  PhotometricOptions photometric;

  // Throws InputError naming the option (e.g. "mirror_probability", "photometric.blur.max").
  void validate() const;
};

// Applies the extra rotation of camera b, the mirror, then the photometric effects (last, so
// that the warp does not smooth the sensor noise), each with its probability. The same rng state
// gives the same sample; the input's pixel buffers are never written (Mats are replaced), so a
// copy of the struct made before keeps its values.
void augment(PairSample& sample, const AugmentOptions& options, std::mt19937& rng);

}  // namespace matchloc::stage2
