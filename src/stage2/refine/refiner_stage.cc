#include "stage2/refine/refiner_stage.h"

#include "core/error.h"

namespace matchloc::stage2 {

RefinerStage::RefinerStage(std::unique_ptr<PoseRefiner> refiner, const PairInputOptions& inputs,
                           double min_confidence)
    : refiner_(std::move(refiner)), maker_(inputs, min_confidence) {
  if (!refiner_) throw std::invalid_argument("RefinerStage: no refiner");
}

void RefinerStage::process(FrameWindow& window, const Camera& camera) const {
  WindowPair& pair = window.pairs().back();
  const auto& frames = window.frames();
  PairReport& report = pair.report;
  const PairSample sample = maker_.make(frames[frames.size() - 2], frames.back(), camera,
                                        pair.matches, report.two_view, report.pose.pose);
  report.pose.pose = refiner_->refine(sample);
  report.amended_by.push_back(name());
}

}  // namespace matchloc::stage2
