#include "stage2/refine/refiner_stage.h"

#include <algorithm>

#include "core/error.h"

namespace matchloc::stage2 {

namespace {
constexpr const char* kUseNames[] = {"pose", "magnitude", "length"};  // in the enum's order
}  // namespace

RefinerUse parse_refiner_use(const std::string& name) {
  for (int k = 0; k < 3; ++k)
    if (name == kUseNames[k]) return static_cast<RefinerUse>(k);
  throw InputError("--refiner-use", "unknown use '" + name + "' (known: magnitude, length, pose)");
}

std::string to_string(RefinerUse use) { return kUseNames[static_cast<int>(use)]; }

RefinerStage::RefinerStage(std::unique_ptr<PoseRefiner> refiner, const PairInputOptions& inputs,
                           double min_confidence, RefinerUse use)
    : refiner_(std::move(refiner)), maker_(inputs, min_confidence), use_(use) {
  if (!refiner_) throw std::invalid_argument("RefinerStage: no refiner");
}

void RefinerStage::process(FrameWindow& window, const Camera& camera) const {
  WindowPair& pair = window.pairs().back();
  const auto& frames = window.frames();
  PairReport& report = pair.report;
  const PairSample sample = maker_.make(frames[frames.size() - 2], frames.back(), camera,
                                        pair.matches, report.two_view, report.pose.pose);
  const Pose refined = refiner_->refine(sample);
  const auto& measured = report.two_view.geometry;
  if (use_ == RefinerUse::length) {
    // Along stage 1's translation, whatever gave it (nothing to scale for a stationary pair).
    const double norm = report.pose.pose.t.norm();
    if (norm > 0)
      report.pose.pose.t *= std::max(0.0, refined.t.dot(report.pose.pose.t) / norm) / norm;
  } else if (use_ == RefinerUse::pose || !measured) {
    report.pose.pose = refined;
  } else if (measured->model == GeometryModel::essential) {
    // The pose's R is the measured one (the heuristics keep it); the measured unit direction
    // takes the refined translation's length along it.
    const Eigen::Vector3d& direction = measured->direction;
    report.pose.pose.t = std::max(0.0, refined.t.dot(direction)) * direction;
  } else {  // stationary: the rotation was measured, the (small) translation was assumed zero
    report.pose.pose.t = refined.t;
  }
  report.amended_by.push_back(name());
}

}  // namespace matchloc::stage2
