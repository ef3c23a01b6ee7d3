// deep/raft: RAFT-small optical flow (Teed and Deng, ECCV 2020; github.com/princeton-vl/RAFT,
// core/raft.py with args.small: fnet/cnet SmallEncoders, all-pairs correlation pyramid of 4
// levels and radius 3, SmallUpdateBlock with a ConvGRU, upflow8), as the original's demo runs it:
// RGB 0..255 input (gray replicated to three channels, BGR reordered), InputPadder's replicate
// padding to a multiple of 8, the flow cropped back to the image.
//
// Two uses of the same network:
//   make_raft_flow     a FlowEstimator: the flow from one image to another (the refinement
//                      stage's flow input);
//   make_raft_matcher  the dense matcher "raft": prepare() runs a frame's encoders once (a frame
//                      is shared by two consecutive pairs); match() runs the updates from a to b
//                      and from b to a, samples the forward flow on a grid and gives each match
//                      the confidence 1 / (1 + (e / fb_tolerance_px)^2) of its forward-backward
//                      error e, as the "dis" matcher does.
// At KITTI size (1226x370, padded to 1232x376) on 2 CPU threads a pair costs about 2.7 CPU
// seconds: 0.24 for the new frame's encoders, 1.1 for each direction's 12 updates (15 ms of
// each update is the correlation lookup); about 1.4 s of wall time on two free cores (CPU time
// / 2: the machine it was measured on was shared with other jobs). backward_iterations trades
// the backward check's accuracy for time (6: 1.9 CPU s a pair).
//
// Weights: a .safetensors of RAFT-small's state dict without the "module." prefix, loaded
// strictly (all 106 tensors, names and shapes checked). The official checkpoint raft-small.pth
// (models.zip of the RAFT repository's download_models.sh) is a DataParallel dict whose names
// start with "module."; convert it once with
//     tools/convert_weights.py raft-small.pth raft-small.safetensors
// which strips that prefix (the matcher factory looks for raft-small/raft-small.safetensors in
// the models folder; --weights gives any other path). ../shared/models/raft-small holds only seeded
// random weights in this layout (raft_small_random_q8.safetensors), on which the port is checked
// tensor for tensor against the original.
#pragma once

#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "matching/flow.h"
#include "matching/matcher.h"

namespace matchloc::deep {

struct RaftOptions {
  std::string weights;         // the .safetensors file (see above)
  std::string device = "cpu";  // "cpu", or "cuda" where LibTorch has CUDA
  int iterations = 12;         // GRU updates of the flow from a to b (the original's default)
  // Updates of the backward flow (b to a) that only checks the forward one; 0: `iterations`.
  int backward_iterations = 0;
};

// InputError for a missing, wrong (another model's) or truncated weights file, an unknown or
// unavailable device, or options out of range. estimate() takes 8-bit gray or BGR images of one
// size, at least 128 pixels each way (the coarsest correlation level needs 2x2 cells), and
// throws std::invalid_argument otherwise.
std::unique_ptr<FlowEstimator> make_raft_flow(const RaftOptions& options);

class RaftMatcher : public Matcher {
 public:
  std::string name() const override { return "raft"; }
  std::vector<Match> match(const FrameFeatures& a, const FrameFeatures& b) const override {
    return match_with_flow(a, b, nullptr);
  }
  // The matches and, when flow_ab is given, the dense forward flow they were sampled from
  // (CV_32FC2 of the image size, as FlowEstimator::estimate), computed once.
  virtual std::vector<Match> match_with_flow(const FrameFeatures& a, const FrameFeatures& b,
                                             cv::Mat* flow_ab) const = 0;
  // The forward flow alone, from two frames of this matcher's prepare.
  virtual cv::Mat flow(const FrameFeatures& a, const FrameFeatures& b) const = 0;
};

// grid_step: pixels between the grid samples (>= 1); fb_tolerance_px: the forward-backward
// error giving confidence 0.5 (> 0). InputError as make_raft_flow. prepare() needs an image of
// at least 128x128 pixels (std::invalid_argument otherwise).
std::unique_ptr<RaftMatcher> make_raft_matcher(const RaftOptions& options, int grid_step,
                                               float fb_tolerance_px);

}  // namespace matchloc::deep
