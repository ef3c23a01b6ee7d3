// stage2/refine: the refiner as a step of the pipeline: a PairStage that makes the newest pair's
// inputs exactly as training made them and replaces its stage-1 pose by the refined one.
#pragma once

#include <memory>
#include <string>

#include "pipeline/window.h"
#include "stage2/inputs/pair_inputs.h"
#include "stage2/refine/refiner_library.h"

namespace matchloc::stage2 {

class RefinerStage final : public PairStage {
 public:
  // `min_confidence`: the run's two-view option (which matches the flow densifies).
  RefinerStage(std::unique_ptr<PoseRefiner> refiner, const PairInputOptions& inputs,
               double min_confidence);
  std::string name() const override { return "refiner"; }
  void process(FrameWindow& window, const Camera& camera) const override;

 private:
  std::unique_ptr<PoseRefiner> refiner_;
  PairSampleMaker maker_;
};

}  // namespace matchloc::stage2
