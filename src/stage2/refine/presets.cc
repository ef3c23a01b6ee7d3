#include "stage2/refine/presets.h"

#include "core/error.h"

namespace matchloc::stage2 {
namespace {

TrainPreset make(const std::string& name, cv::Size size, std::vector<int> steps, int epochs,
                 int batch_size, std::string encoder) {
  TrainPreset preset;
  preset.name = name;
  preset.inputs.size = size;
  preset.inputs.steps = std::move(steps);
  preset.epochs = epochs;
  preset.batch_size = batch_size;
  preset.encoder = std::move(encoder);
  return preset;
}

}  // namespace

void TrainPreset::validate() const {
  inputs.validate();
  if (epochs < 1) throw InputError("--epochs", "must be at least 1");
  if (batch_size < 1) throw InputError("--preset", "batch_size must be at least 1");
  if (!(learning_rate > 0)) throw InputError("--preset", "learning_rate must be positive");
  if (!(beta >= 0)) throw InputError("--preset", "beta must not be negative");
  if (!(val_share >= 0 && val_share < 1)) throw InputError("--val-share", "must be in [0, 1)");
}

const std::vector<TrainPreset>& train_presets() {
  // Pairs i -> i+1 and i -> i+2 of 1 Hz input: the intervals the refiner meets at 1 Hz with a
  // dropped frame. quick trains at a quarter of full's pixels so that 2 cores manage it.
  static const std::vector<TrainPreset> presets = {
      make("smoke", {64, 32}, {1}, 2, 4, "resnet18"),
      make("quick", {208, 64}, {1, 2}, 12, 16, "resnet18"),
      make("full", {416, 128}, {1, 2, 3}, 40, 16, "resnet34"),
  };
  return presets;
}

const TrainPreset& train_preset(const std::string& name) {
  std::string known;
  for (const TrainPreset& preset : train_presets()) {
    if (preset.name == name) return preset;
    known += (known.empty() ? "" : ", ") + preset.name;
  }
  throw InputError("--preset", "unknown preset '" + name + "' (known: " + known + ")");
}

}  // namespace matchloc::stage2
