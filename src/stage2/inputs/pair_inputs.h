// stage2/inputs: the inputs of the learned refiner (the paper's "CNN refinement model") for each
// pair of frames of a sequence: both images, a depth map of each, the flow between them, the
// time interval and the stage-1 relative pose, with the ground-truth pose as the target,
// resized to the network's input size. Computed once by running stage 1 (cache.h stores them).
#pragma once

#include <cstddef>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "depth/depth_estimator.h"
#include "io/sequence.h"
#include "matching/flow.h"
#include "matching/matcher.h"
#include "pipeline/odometry.h"
#include "stage2/augment/pair_sample.h"

namespace matchloc::stage2 {

struct PairInputOptions {
  std::string depth = "triangulated";  // depth/depth_estimator.h: "none", "triangulated", "midas"
  // "matches": the stage-1 inliers' displacements densified (depth/match_flow.h; the confident
  // matches where nothing was measured); "dis": OpenCV's DIS optical flow (medium preset);
  // "raft": RAFT-small (needs LibTorch; its default weights, as `--matcher raft`), at the
  // frames' own size.
  std::string flow = "matches";
  cv::Size size{416, 128};  // network input: images, depths and flow resized, intrinsics scaled
  // Pairs i -> i + k for each k (in usable frames: a frame stage 1 skipped does not count);
  // k = 1 takes the pipeline's own pair, k > 1 is matched and measured anew from the prepared
  // frames with the same two-view and heuristic options.
  std::vector<int> steps{1};
  TriangulatedDepthOptions triangulation;
  DensifyOptions flow_densify;
  // Throws InputError naming the option that is out of range or unknown.
  void validate() const;
};
nlohmann::json to_json(const PairInputOptions& options);

// The refiner's sample of one pair from what the pipeline holds (both frames, the pair's
// matches, its two-view result and stage-1 pose): depth maps, flow and dt, resized to
// options.size. Used for training (build_pair_inputs) and at inference (stage2/refine) alike, so
// that both see the same inputs. The target is left identity: the caller sets it where the truth
// is known.
class PairSampleMaker {
 public:
  // `min_confidence`: of the matches densified into flow where nothing was measured (the
  // two-view options' own). Validates the options (InputError).
  PairSampleMaker(const PairInputOptions& options, double min_confidence);
  PairSample make(const WindowFrame& a, const WindowFrame& b, const Camera& camera,
                  const std::vector<Match>& matches, const TwoViewResult& two_view,
                  const Pose& stage1) const;
  const PairInputOptions& options() const { return options_; }

 private:
  cv::Mat flow(const cv::Mat& a, const cv::Mat& b, const std::vector<Match>& matches,
               const TwoViewResult& two_view) const;

  PairInputOptions options_;
  double min_confidence_;
  std::unique_ptr<DepthEstimator> depth_;
  std::unique_ptr<FlowEstimator> raft_;  // with flow "raft" only
};

struct PairInput {
  std::size_t from = 0, to = 0;  // frame indices into the sequence
  int step = 1;
  PosePath path = PosePath::degenerate;  // how stage 1 made sample.stage1
  PairSample sample;
};

struct PairInputs {
  std::vector<PairInput> pairs;       // in the order the frames come, then by step
  std::vector<std::string> warnings;  // stage 1's (skipped frames)
};

using InputProgress = std::function<void(std::size_t done, std::size_t total)>;

// Runs stage 1 (run_odometry with `odometry`) over the sequence with the caller's matcher and
// builds one PairSample per pair and step: target = ground truth b_from_a where the sequence
// has it, identity otherwise; stage1 = the pipeline's pose (the heuristics applied); images 8-bit
// gray. Validates the options first; InputError as run_odometry.
PairInputs build_pair_inputs(const io::Sequence& sequence, const Matcher& matcher,
                             const OdometryOptions& odometry, const PairInputOptions& options,
                             const InputProgress& progress = {});

}  // namespace matchloc::stage2
