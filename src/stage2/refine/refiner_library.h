// stage2/refine: the learned refiner seen from the program, in plain C++. PoseRefiner is a
// trained model (one member or an ensemble); TrainJob is what `matchloc train` asks for. Both
// come from libmatchloc_learned.so (stage2/train/learned_refiner.cc), opened at their first
// use as the learned matchers are, so that the program itself never links LibTorch.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/pose.h"
#include "stage2/augment/pair_sample.h"
#include "stage2/refine/presets.h"

namespace matchloc::stage2 {

class PoseRefiner {
 public:
  virtual ~PoseRefiner() = default;
  virtual std::size_t members() const = 0;
  // The refined b_from_a of one pair whose inputs were made as the model was trained
  // (PairSampleMaker with its PairInputOptions; sample.stage1 the stage-1 pose).
  virtual Pose refine(const PairSample& sample) = 0;
};

struct TrainJob {
  std::vector<PairSample> train, val;  // val may be empty: no best-on-validation copy
  TrainPreset preset;                  // the network and its schedule
  int ensemble = 1;                    // members, seeds seed + k
  uint64_t seed = 0;
  bool resume = false;  // continue out_dir's checkpoints
  std::string device = "cpu";
  std::string out_dir;
  bool progress = true;
};

struct TrainSummary {
  std::string model;                      // relative to out_dir: a .safetensors or ensemble.json
  std::vector<std::string> weight_files;  // relative to out_dir, every member's
  bool completed = false;
  std::vector<double> final_train_loss;  // per member, its last epoch
  std::vector<double> best_val_loss;     // per member; NaN without validation
};

// Bumped whenever RefinerRegistry, TrainJob, TrainPreset or TrainSummary change.
inline constexpr int kRefinerAbiVersion = 1;

struct RefinerRegistry {
  int abi_version = kRefinerAbiVersion;
  std::size_t registry_size = sizeof(RefinerRegistry);
  std::size_t job_size = sizeof(TrainJob);
  // path: a member's .safetensors or a folder with ensemble.json; device "cpu", "cuda", ...
  std::function<std::unique_ptr<PoseRefiner>(const std::string& path, const std::string& device)>
      load;
  std::function<TrainSummary(const TrainJob&)> train;
};

inline constexpr const char* kRefinerEntryPoint = "matchloc_refiner_registry";
using RefinerEntryPoint = const RefinerRegistry* (*)();

// The library's refiner registry, opening it at the first call. InputError(where, ...) without
// LibTorch, without the library, or from another build.
const RefinerRegistry& refiner_registry(const std::string& where);

}  // namespace matchloc::stage2
