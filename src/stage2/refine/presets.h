// stage2/refine: the training presets of `matchloc train`: the inputs (size, pair steps,
// depth and flow sources) and the network with its schedule, in one table so that the program
// (which computes the inputs) and the learned library (which trains) read the same values.
#pragma once

#include <string>
#include <vector>

#include "stage2/inputs/pair_inputs.h"

namespace matchloc::stage2 {

struct TrainPreset {
  std::string name;
  PairInputOptions inputs;
  std::string encoder = "resnet18";  // stage2/model: resnet18, resnet34, efficientnet-b0
  bool use_stage1_pose = true;       // false: the paper's second-stage-only rows
  bool augment = true;
  int epochs = 10;
  int batch_size = 16;
  double learning_rate = 3e-4;
  double beta = 10.0;  // L_t + beta L_r: a radian weighs as 10 m (rotations are small)
  // L_t relative to the true length (PoseLossOptions): in metres, the long pairs across the
  // synthetic gaps decide what the quick preset learns, and on KITTI 07 frames 100-159 its R_t
  // was 1.07 m against 0.58 m relative (the speed prior's 0.60 m).
  bool relative_translation = true;
  // Without --val: this share of the training sequences (at least one of two or more) is held
  // back for validation, whole sequences.
  double val_share = 0.15;

  void validate() const;  // InputError("--preset" / the option) for a bad value
};

// "smoke" (a few seconds: tests), "quick" (2 CPU cores, under 20 minutes with its features on
// the README's data) and "full".
const std::vector<TrainPreset>& train_presets();
// InputError("--preset", ...) naming the known ones.
const TrainPreset& train_preset(const std::string& name);

}  // namespace matchloc::stage2
