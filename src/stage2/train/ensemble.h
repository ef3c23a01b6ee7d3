// stage2/train: using trained refiners: one member or an ensemble of them (ensemble.json), whose
// prediction is the mean translation and the average rotation (principal eigenvector of
// sum q q^T, Markley et al. 2007), and refine(PairSample) as the plain-C++ inference entry.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "core/pose.h"
#include "stage2/augment/pair_sample.h"
#include "stage2/model/refiner_network.h"
#include "stage2/train/sample_tensors.h"

namespace matchloc::stage2 {

// The average rotation of unit quaternions (w, x, y, z): the principal eigenvector of
// sum_i w_i q_i q_i^T (sign-invariant: q and -q count the same), returned with the sign of the
// first quaternion (dot >= 0). Weights empty = all 1. InputError when empty or sizes differ.
Eigen::Vector4d average_quaternions(const std::vector<Eigen::Vector4d>& quaternions,
                                    const std::vector<double>& weights = {});

class RefinerModel {
 public:
  // path: one member's .safetensors file (input options from input_options.json beside it, else
  // derived from its in_channels with dt_scale 1), or a folder holding ensemble.json.
  // device: "cpu", "cuda", ... InputError for anything unusable.
  static RefinerModel load(const std::string& path, const std::string& device = "cpu");

  std::size_t members() const { return networks_.size(); }
  const InputOptions& input_options() const { return input_; }

  // The averaged prediction for a batch (inputs [B, C, H, W], stage1_pose [B, 7]) under
  // InferenceMode, members in eval mode; t [B, 3] mean, q [B, 4] average_quaternions per item.
  RefinedPose predict(const torch::Tensor& inputs, const torch::Tensor& stage1_pose);
  // One pair: to_network_input, predict, back to a Pose b_from_a.
  Pose refine(const PairSample& sample);

 private:
  std::vector<std::shared_ptr<RefinerNetwork>> networks_;
  InputOptions input_;
  torch::Device device_{torch::kCPU};
};

}  // namespace matchloc::stage2
