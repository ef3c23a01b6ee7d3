// stage2/refine: the refiner as a step of the pipeline: a PairStage that makes the newest pair's
// inputs exactly as training made them and replaces its stage-1 pose by the refined one.
#pragma once

#include <memory>
#include <string>

#include "pipeline/window.h"
#include "stage2/inputs/pair_inputs.h"
#include "stage2/refine/refiner_library.h"

namespace matchloc::stage2 {

// What the refined pose replaces. `pose`: all of it, as the paper does. `magnitude`: only what
// stage 1 could not measure: a measured rotation stays, a measured direction keeps its line and
// takes the refined translation's length along it; where nothing was measured (the heuristics'
// pairs) the refined pose replaces all. `length`: only the length, everywhere: the rotation and
// the direction stay stage 1's, measured or the heuristics' (whose evidence rules give better
// rotations than the quick preset's network: synthetic R_r 0.0517 rad against 0.0539).
enum class RefinerUse { pose, magnitude, length };
RefinerUse parse_refiner_use(const std::string& name);  // InputError("--refiner-use", ...)
std::string to_string(RefinerUse use);

class RefinerStage final : public PairStage {
 public:
  // `min_confidence`: the run's two-view option (which matches the flow densifies).
  RefinerStage(std::unique_ptr<PoseRefiner> refiner, const PairInputOptions& inputs,
               double min_confidence, RefinerUse use = RefinerUse::pose);
  std::string name() const override { return "refiner"; }
  void process(FrameWindow& window, const Camera& camera) const override;

 private:
  std::unique_ptr<PoseRefiner> refiner_;
  PairSampleMaker maker_;
  RefinerUse use_;
};

}  // namespace matchloc::stage2
