// deep: ALIKED (Zhao et al. 2023; Shiaoming/ALIKED), keypoints and SDDH descriptors from a small
// CNN with deformable convolutions, matched by mutual nearest neighbours. Variants t16 and n16,
// weights from the original state dict converted to safetensors (same tensor names).
#pragma once

#include <memory>
#include <string>

#include "matching/matcher.h"

namespace matchloc::deep {

struct AlikedOptions {
  std::string variant = "t16";  // "t16" or "n16"
  std::string weights;          // .safetensors of that variant (required)
  std::string device = "cpu";   // "cpu", or "cuda" where LibTorch has it
  // Detection as the original's defaults: peaks of the 5x5-NMS score map above score_threshold,
  // at most max_keypoints of them (the strongest); top_k > 0 keeps the top_k strongest peaks
  // instead, whatever their score.
  float score_threshold = 0.2f;
  int max_keypoints = 5000;
  int top_k = -1;
  // Mutual nearest neighbours whose cosine similarity reaches this (-1: every mutual pair, the
  // rule of the benchmark; the repository's demos use 0.75 and 0.9).
  float min_similarity = -1.f;
};

// The matcher "aliked-t16" or "aliked-n16" (by options.variant). Loads and checks the weights
// (InputError naming the file when it is not this variant's state dict) and the options
// (InputError for an unknown variant or device, or out-of-range detection settings). The gray
// image is the model's RGB input with three equal channels.
std::unique_ptr<Matcher> make_aliked_matcher(const AlikedOptions& options);

}  // namespace matchloc::deep
