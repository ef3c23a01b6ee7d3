#include "stage2/model/loftr_init.h"

#include <map>

#include "core/error.h"
#include "io/safetensors.h"

namespace matchloc::stage2 {
namespace {

const std::string kPrefix = "backbone.";

// Whether a LoFTR backbone tensor has a counterpart: conv1, bn1 and blocks 0 and 1 of layer1..4
// (not the FPN's layer*_outconv*, not the BatchNorm counters).
bool is_mapped(const std::string& name) {
  if (name.rfind(kPrefix, 0) != 0) return false;
  const std::string local = name.substr(kPrefix.size());
  if (local.find("outconv") != std::string::npos) return false;
  if (local.find("num_batches_tracked") != std::string::npos) return false;
  return true;
}

}  // namespace

void init_encoder_from_loftr(Encoder& encoder, const std::string& path, int64_t image_channels) {
  const io::SafetensorsFile file(path);
  std::map<std::string, torch::Tensor> ours;
  for (const auto& item : encoder.named_parameters(true)) ours[item.key()] = item.value();
  for (const auto& item : encoder.named_buffers(true)) ours[item.key()] = item.value();
  torch::NoGradGuard no_grad;
  int mapped = 0;
  for (const std::string& name : file.names()) {
    if (!is_mapped(name)) continue;
    const std::string local = name.substr(kPrefix.size());
    const auto target = ours.find(local);
    if (target == ours.end())
      throw InputError(path, "LoFTR tensor '" + name + "' has no counterpart '" + local +
                                 "' in the encoder (not a ResNet?)");
    std::vector<float> values = file.read_floats(name);
    const torch::Tensor theirs =
        torch::from_blob(values.data(), file.tensor(name).shape, torch::kFloat32).clone();
    torch::Tensor& our = target->second;
    const bool first_conv = local == "conv1.weight";
    const int64_t in_per_stream =
        first_conv ? image_channels : (theirs.dim() == 4 ? theirs.size(1) : 0);
    if (theirs.dim() != our.dim() || 2 * theirs.size(0) > our.size(0) ||
        (theirs.dim() == 4 && (2 * in_per_stream > our.size(1) || theirs.size(2) != our.size(2) ||
                               theirs.size(3) != our.size(3))))
      throw InputError(path,
                       "LoFTR tensor '" + name + "' does not fit the encoder's '" + local + "'");
    const int64_t out = theirs.size(0);
    if (theirs.dim() == 1) {  // BatchNorm weight, bias, running_mean, running_var
      for (int64_t stream = 0; stream < 2; ++stream)
        our.slice(0, stream * out, (stream + 1) * out).copy_(theirs);
    } else {
      our.slice(0, 0, 2 * out).zero_();
      const torch::Tensor block =
          first_conv ? (theirs / static_cast<double>(image_channels))
                           .expand({out, image_channels, theirs.size(2), theirs.size(3)})
                     : theirs;
      for (int64_t stream = 0; stream < 2; ++stream)
        our.slice(0, stream * out, (stream + 1) * out)
            .slice(1, stream * in_per_stream, (stream + 1) * in_per_stream)
            .copy_(block);
    }
    ++mapped;
  }
  if (mapped == 0) throw InputError(path, "has no LoFTR backbone tensors (backbone.*)");
}

}  // namespace matchloc::stage2
