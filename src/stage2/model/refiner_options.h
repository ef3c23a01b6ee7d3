// The options of the learned second-stage pose refiner (network, head, composition with the
// stage-1 pose, encoder initialisation) and of its training loss, with checks and JSON, so that a
// saved refiner can be rebuilt exactly. Plain C++.
#pragma once

#include <string>
#include <vector>

namespace matchloc::stage2 {

// The encoders the refiner can use (the names RefinerOptions::encoder accepts).
const std::vector<std::string>& known_encoder_names();
// The same, as one line "resnet18, resnet34, ..." for messages.
std::string known_encoder_names_text();

struct RefinerOptions {
  // "resnet18", "resnet34" or "efficientnet-b0".
  std::string encoder = "resnet18";
  // Channels of the stacked input: both images, depth maps, optical flow, time interval...
  int in_channels = 9;
  // Channels of ONE image; the input starts with image a's channels, then image b's (used by the
  // LoFTR initialisation, which maps its grayscale filters onto them).
  int image_channels = 3;
  // true: the paper's full model, t = t_stage1 + t_cnn, q = normalize(q_stage1 + q_cnn).
  // false: the second-stage-only mode (t_base = 0, q_base = identity, no stage-1 input).
  bool use_stage1_pose = true;
  // With use_stage1_pose: the 7 numbers of the stage-1 pose are also inputs of the head MLP.
  bool stage1_pose_to_head = true;
  // The paper's w = exp(w_prelim): the quaternion's scalar part lives in log space before the
  // normalisation, so that w > 0 always. The head's output adds to log(w_base) (w_base of the
  // stage-1 quaternion taken with w >= 0; 0 for second-stage-only since w_base = 1), so that an
  // untrained refiner still returns the base pose.
  bool log_scalar_part = false;
  // Widths of the head's hidden layers (ReLU after each); empty: one linear layer.
  std::vector<int> head_hidden = {256};
  // "scratch" (random, torchvision's init) or "loftr" (ResNet encoders only: the first layers
  // from the coarse-LoFTR ResNet-FPN at encoder_init_weights, see loftr_init.h).
  std::string encoder_init = "scratch";
  std::string encoder_init_weights;
  // EfficientNet's stochastic depth probability of the last block (torchvision: 0.2); 0 = off.
  double stochastic_depth = 0.0;

  // InputError naming the first bad option.
  void validate() const;
  std::string to_json() const;
  // InputError(where, ...) for malformed JSON, unknown keys or bad values (validate()).
  static RefinerOptions from_json(const std::string& text, const std::string& where);
};

struct PoseLossOptions {
  // total = L_t + beta * L_r (metres + beta * radians).
  double beta = 1.0;
  // arccos is extended linearly on [1 - eps, 1] (tangent at 1 - eps): finite gradients.
  double eps = 1e-6;
  // false: L_t = |t - t_gt| in metres, as the challenge metric counts it. true: divided by
  // max(|t_gt|, relative_floor_m), so that a 5 m pair weighs as much as a 300 m one across a gap
  // (in metres the long pairs of a mixed training set decide what the network learns).
  bool relative_translation = false;
  double relative_floor_m = 1.0;

  void validate() const;
};

}  // namespace matchloc::stage2
