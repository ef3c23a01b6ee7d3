// stage2/augment: photometric augmentations (the paper's "standard visual augmentations"), so
// that the refiner generalises to new lighting and sensors. They change the images only: flow,
// depth, camera and poses stay as they are, bit for bit.
#pragma once

#include <opencv2/core.hpp>
#include <random>
#include <string>

#include "stage2/augment/pair_sample.h"

namespace matchloc::stage2 {

// An effect applied with `probability`, with its strength drawn uniformly from [min, max].
struct RandomEffect {
  double probability = 0;
  double min = 0, max = 0;
};

struct PhotometricOptions {
  RandomEffect brightness{0.5, -0.2, 0.2};  // added, as a fraction of 255
  RandomEffect contrast{0.5, 0.8, 1.2};     // factor about the image's mean grey level
  RandomEffect gamma{0.3, 0.8, 1.25};       // out = 255 (in / 255)^gamma
  RandomEffect noise{0.3, 0.0, 5.0};        // Gaussian noise sigma, grey levels
  RandomEffect blur{0.2, 0.3, 1.5};         // Gaussian blur sigma, pixels
  RandomEffect shadow{0.3, 0.2, 0.6};       // fraction of the light a shadow takes away
  int max_shadows = 3;                      // each image gets 1..max_shadows when it has shadows

  // Throws InputError naming the option (e.g. "photometric.gamma.min") for a probability
  // outside [0, 1], min > max, or a strength that cannot make an image.
  void validate() const;
};

// The image (CV_8UC1 or CV_8UC3, InputError otherwise) with the effects drawn from `rng`, each
// independently; same type and size.
// Soft shadows are random star-shaped polygons, darkened with blurred edges.
cv::Mat photometric(const cv::Mat& image, const PhotometricOptions& options, std::mt19937& rng);

// Both images of the sample, each with its own draws.
void photometric(PairSample& sample, const PhotometricOptions& options, std::mt19937& rng);

}  // namespace matchloc::stage2
