// stage2/train: turning one PairSample into the tensors the refiner sees (stacked input maps, the
// stage-1 pose as a 7-vector, the ground truth as t [3] and q [4]) and stacking them into batches.
//
// Channel order of the stacked input [C, H, W], all at the sample's size:
//   image a (image_channels), image b (image_channels): 8-bit / 255; gray, or BGR in OpenCV's
//     channel order when color (a gray sample is replicated, a BGR one converted to gray);
//   depth a, depth b: each divided by the median of its known (finite, > 0) values, 0 unknown;
//   flow x, flow y: a -> b in pixels divided by the image WIDTH (both components), NaN -> 0;
//   flow validity (with flow_validity_channel): 1 where the flow is known, 0 else;
//   time interval: the constant dt / dt_scale (the paper's time-interval feature map).
#pragma once

#include <torch/torch.h>

#include <string>
#include <vector>

#include "stage2/augment/pair_sample.h"
#include "stage2/model/refiner_options.h"

namespace matchloc::stage2 {

struct InputOptions {
  bool color = false;                 // 3 channels per image (BGR) instead of 1 (gray)
  bool flow_validity_channel = true;  // one more channel: 1 where the flow is known
  double dt_scale = 1.0;              // time channel = dt [s] / dt_scale

  int image_channels() const { return color ? 3 : 1; }
  void validate() const;  // InputError naming the option
  std::string to_json() const;
  static InputOptions from_json(const std::string& text, const std::string& where);
};

// The channel count of to_network_input's stack: 2 * image_channels + 4 + validity + 1.
int input_channels(const InputOptions& options);

// InputError when refiner.in_channels or refiner.image_channels disagree with the input options.
void check_compatible(const RefinerOptions& refiner, const InputOptions& input);

struct NetworkInput {
  torch::Tensor inputs;       // [C, H, W] float32
  torch::Tensor stage1_pose;  // [7] float32 [tx, ty, tz, qw, qx, qy, qz] (quaternion.h)
  torch::Tensor t_gt;         // [3] float32, of sample.target
  torch::Tensor q_gt;         // [4] float32 (w, x, y, z), w >= 0
};

// InputError (via validate(sample)) when the sample is inconsistent.
NetworkInput to_network_input(const PairSample& sample, const InputOptions& options);

// The items stacked along a new first dimension ([B, ...]); InputError when empty or the sizes
// differ.
NetworkInput stack_batch(const std::vector<NetworkInput>& items);

}  // namespace matchloc::stage2
