// The learned second-stage pose refiner as a torch::nn module: an encoder over the stacked inputs,
// a head MLP predicting 3 translation and 4 quaternion numbers, and their composition with the
// stage-1 pose (the paper's t = t_base + t_cnn, q = normalize(q_base + q_cnn)); saving and
// loading it as one safetensors file that also holds its options as JSON.
// Poses are [B, 7] tensors [tx, ty, tz, qw, qx, qy, qz] of camera_b_from_camera_a
// (quaternion scalar first, see quaternion.h).
#pragma once

#include <torch/torch.h>

#include <memory>
#include <string>

#include "stage2/model/encoders.h"
#include "stage2/model/refiner_options.h"

namespace matchloc::stage2 {

struct RefinedPose {
  torch::Tensor t;                                              // [B, 3]
  torch::Tensor q;                                              // [B, 4], unit, (w, x, y, z)
  torch::Tensor pose() const { return torch::cat({t, q}, 1); }  // [B, 7]
};

class RefinerNetwork : public torch::nn::Module {
 public:
  // Builds the network from validated options, encoder as initialised by torchvision's rules and
  // the head's last layer zero (an untrained refiner returns the base pose). encoder_init is not
  // applied here: make_refiner() does that.
  explicit RefinerNetwork(const RefinerOptions& options);

  // inputs [B, in_channels, H, W]; stage1_pose [B, 7] with use_stage1_pose, else undefined.
  // InputError when the shapes do not fit the options.
  RefinedPose forward(const torch::Tensor& inputs, const torch::Tensor& stage1_pose = {});

  const RefinerOptions& options() const { return options_; }
  Encoder& encoder() { return *encoder_; }

 private:
  RefinerOptions options_;
  std::shared_ptr<Encoder> encoder_;
  torch::nn::Sequential head_{nullptr};
};

// RefinerNetwork(options) with the encoder initialised as options.encoder_init says.
std::shared_ptr<RefinerNetwork> make_refiner(const RefinerOptions& options);

// Every parameter and buffer under its module path (F32; BatchNorm counters I64) and, in the
// metadata, "matchloc.refiner_options" = options.to_json().
void save_refiner(RefinerNetwork& network, const std::string& path);
// The network saved by save_refiner, in training mode as built. InputError(path, ...) when the
// options are missing or bad, or a tensor is missing, extra, of another shape or dtype.
std::shared_ptr<RefinerNetwork> load_refiner(const std::string& path);

}  // namespace matchloc::stage2
