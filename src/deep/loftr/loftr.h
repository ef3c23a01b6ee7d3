// deep/loftr: LoFTR dense matching (zju3dv/LoFTR) as Matchers, on LibTorch behind this plain
// header.
//
// - "loftr-coarse": the trained coarse-only student of Kolkir/Coarse_LoFTR_TRT
//   (coarse_loftr.safetensors): matches on the 1/16 grid, refined to sub-pixel points by
//   tracking image corners of each matched cell from the first image into the second
//   (pyramidal Lucas-Kanade started at the coarse displacement, forward-backward checked).
// - "loftr": the full outdoor LoFTR (1/8 coarse grid + 1/2 fine level), weights in the layout
//   of the official outdoor_ds.ckpt converted to safetensors.
//
// Images are cropped at the bottom and right to a multiple of the coarse cell (16 resp. 8 px;
// KITTI's 1226x370 -> 1216x368); matches are in the pixels of the images as given. The network
// runs on pairs: prepare() computes each frame's backbone features once, match() runs the
// transformer of the two frames, the coarse matching (conf > threshold, 2 border cells removed,
// mutual nearest neighbour, as the original) and the refinement. Matches outside either mask are
// dropped.
//
// Confidence = conf^(ln 0.5 / ln threshold) for the dual-softmax value conf: monotone, 0.5 at
// the threshold and 1 at 1, so that a pipeline's min_confidence 0.5 keeps what the threshold
// keeps (LoFTR's own threshold 0.2 maps to 0.5). loftr-coarse's default threshold is 0.01 (the
// repository demo's): the tracking rejects most wrong cells, and the extra matches raise
// AUC@10 on the 150 KITTI pairs from 47 (0.2) to 88 at a 0.9 px RANSAC.
#pragma once

#include <memory>
#include <string>

#include "matching/matcher.h"

namespace matchloc::deep {

enum class LoftrVariant { coarse, full };

struct LoftrOptions {
  LoftrVariant variant = LoftrVariant::coarse;
  std::string weights;  // .safetensors file; required (see default_loftr_weights)
  std::string device = "cpu";
  // loftr-coarse: sub-pixel tracking of the matched cells (off: one match per cell, at the cell
  // centres). loftr: the fine level (off: the coarse cells' centres).
  bool refine = true;
  // Of the dual-softmax confidence, in (0, 1); 0: the variant's default (loftr-coarse 0.01,
  // loftr 0.2).
  float threshold = 0.f;
};

// "loftr-coarse" or "loftr". Loads the weights (InputError naming the file when they are not the
// variant's: missing, unexpected or misshapen tensors, a truncated file) and checks the device
// and threshold (InputError).
std::unique_ptr<Matcher> make_loftr_matcher(const LoftrOptions& options);

// The variant's weights file relative to a models folder (../shared/models):
// "coarse-loftr/coarse_loftr.safetensors" or "loftr-outdoor/outdoor_ds.safetensors" (the
// converted official checkpoint; only seeded random weights of that layout ship here, in
// "loftr-outdoor-random/loftr_outdoor_random_q8.safetensors").
std::string default_loftr_weights(LoftrVariant variant);

}  // namespace matchloc::deep
