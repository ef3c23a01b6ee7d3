#include "stage2/model/refiner_network.h"

#include <cstring>

#include "core/error.h"
#include "io/safetensors.h"
#include "stage2/model/loftr_init.h"
#include "stage2/model/safetensors_writer.h"

namespace matchloc::stage2 {
namespace {

const char* const kOptionsKey = "matchloc.refiner_options";
constexpr int64_t kPoseSize = 7;
// The smallest stage-1 scalar part whose log the log-scalar mode takes (w_base = 0 is a rotation
// by pi, which that mode cannot represent).
constexpr double kSmallestScalarPart = 1e-6;

std::string shape_text(torch::IntArrayRef shape) {
  std::string text = "[";
  for (std::size_t i = 0; i < shape.size(); ++i) text += (i ? ", " : "") + std::to_string(shape[i]);
  return text + "]";
}

// Every parameter and buffer of the network under its module path.
std::vector<std::pair<std::string, torch::Tensor>> named_tensors(torch::nn::Module& module) {
  std::vector<std::pair<std::string, torch::Tensor>> tensors;
  for (const auto& item : module.named_parameters(true))
    tensors.emplace_back(item.key(), item.value());
  for (const auto& item : module.named_buffers(true))
    tensors.emplace_back(item.key(), item.value());
  return tensors;
}

std::string stored_dtype(const torch::Tensor& tensor) {
  return tensor.scalar_type() == torch::kInt64 ? "I64" : "F32";
}

}  // namespace

RefinerNetwork::RefinerNetwork(const RefinerOptions& options) : options_(options) {
  options_.validate();
  encoder_ = register_module(
      "encoder", make_encoder(options_.encoder, options_.in_channels, options_.stochastic_depth));
  torch::nn::Sequential head;
  int64_t width = encoder_->feature_size() + (options_.stage1_pose_to_head ? kPoseSize : 0);
  for (int hidden : options_.head_hidden) {
    head->push_back(torch::nn::Linear(width, hidden));
    head->push_back(torch::nn::ReLU());
    width = hidden;
  }
  torch::nn::Linear last(width, kPoseSize);
  torch::nn::init::zeros_(last->weight);
  torch::nn::init::zeros_(last->bias);
  head->push_back(last);
  head_ = register_module("head", head);
}

RefinedPose RefinerNetwork::forward(const torch::Tensor& inputs, const torch::Tensor& stage1_pose) {
  if (inputs.dim() != 4 || inputs.size(1) != options_.in_channels)
    throw InputError("refiner", "inputs of shape " + shape_text(inputs.sizes()) +
                                    ", expected [B, " + std::to_string(options_.in_channels) +
                                    ", H, W]");
  const int64_t batch = inputs.size(0);
  const torch::Tensor features = encoder_->forward(inputs);
  torch::Tensor base_t, base_q;
  if (options_.use_stage1_pose) {
    if (!stage1_pose.defined() || stage1_pose.sizes() != torch::IntArrayRef{batch, kPoseSize})
      throw InputError("refiner", "needs the stage-1 pose as [" + std::to_string(batch) + ", 7]");
    base_t = stage1_pose.slice(1, 0, 3);
    base_q = stage1_pose.slice(1, 3, 7);
    base_q = base_q / base_q.norm(2, 1, true);
  } else {
    if (stage1_pose.defined())
      throw InputError("refiner",
                       "second-stage-only (use_stage1_pose false) takes no stage-1 pose");
    base_t = torch::zeros({batch, 3}, features.options());
    base_q = torch::tensor({1.0, 0.0, 0.0, 0.0}, features.options()).expand({batch, 4});
  }
  const torch::Tensor head_input = options_.stage1_pose_to_head
                                       ? torch::cat({features, stage1_pose.to(features.dtype())}, 1)
                                       : features;
  const torch::Tensor output = head_->forward(head_input);
  const torch::Tensor t_cnn = output.slice(1, 0, 3);
  const torch::Tensor q_cnn = output.slice(1, 3, 7);
  torch::Tensor q;
  if (options_.log_scalar_part) {
    // w = exp(w_prelim), w_prelim = log(w_base) + w_cnn, with q_base taken with w_base >= 0.
    base_q = base_q * (1 - 2 * (base_q.slice(1, 0, 1) < 0).to(base_q.dtype()));
    const torch::Tensor w_prelim =
        base_q.slice(1, 0, 1).clamp_min(kSmallestScalarPart).log() + q_cnn.slice(1, 0, 1);
    q = torch::cat({w_prelim.exp(), base_q.slice(1, 1, 4) + q_cnn.slice(1, 1, 4)}, 1);
  } else {
    q = base_q + q_cnn;
  }
  return {base_t + t_cnn, q / q.norm(2, 1, true)};
}

std::shared_ptr<RefinerNetwork> make_refiner(const RefinerOptions& options) {
  auto network = std::make_shared<RefinerNetwork>(options);
  if (options.encoder_init == "loftr")
    init_encoder_from_loftr(network->encoder(), options.encoder_init_weights,
                            options.image_channels);
  return network;
}

void save_refiner(RefinerNetwork& network, const std::string& path) {
  std::vector<TensorToWrite> tensors;
  for (const auto& [name, value] : named_tensors(network)) {
    const std::string dtype = stored_dtype(value);
    const torch::Tensor cpu = value.detach()
                                  .to(torch::kCPU, dtype == "I64" ? torch::kInt64 : torch::kFloat32)
                                  .contiguous();
    TensorToWrite tensor{name, dtype, cpu.sizes().vec(), {}};
    tensor.bytes.resize(cpu.numel() * cpu.element_size());
    std::memcpy(tensor.bytes.data(), cpu.data_ptr(), tensor.bytes.size());
    tensors.push_back(std::move(tensor));
  }
  write_safetensors(path, tensors, {{kOptionsKey, network.options().to_json()}});
}

std::shared_ptr<RefinerNetwork> load_refiner(const std::string& path) {
  const io::SafetensorsFile file(path);
  const auto options_text = file.metadata().find(kOptionsKey);
  if (options_text == file.metadata().end())
    throw InputError(path, std::string("has no ") + kOptionsKey + " (not a saved refiner?)");
  auto network =
      std::make_shared<RefinerNetwork>(RefinerOptions::from_json(options_text->second, path));
  torch::NoGradGuard no_grad;
  const auto tensors = named_tensors(*network);
  for (const auto& [name, value] : tensors) {
    if (!file.contains(name)) throw InputError(path, "has no tensor '" + name + "'");
    const io::StoredTensor& stored = file.tensor(name);
    if (stored.shape != value.sizes().vec() || stored.dtype != stored_dtype(value))
      throw InputError(path, "tensor '" + name + "' is " + stored.dtype + " " +
                                 shape_text(stored.shape) + ", the refiner needs " +
                                 stored_dtype(value) + " " + shape_text(value.sizes()));
    if (stored.dtype == "I64") {
      std::vector<int64_t> values = file.read_integers(name);
      value.copy_(torch::from_blob(values.data(), value.sizes(), torch::kInt64));
    } else {
      std::vector<float> values = file.read_floats(name);
      value.copy_(torch::from_blob(values.data(), value.sizes(), torch::kFloat32));
    }
  }
  if (file.names().size() != tensors.size())
    throw InputError(path, std::to_string(file.names().size() - tensors.size()) +
                               " tensors the refiner does not have (other options?)");
  return network;
}

}  // namespace matchloc::stage2
