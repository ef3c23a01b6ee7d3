// Internal to deep/ (LibTorch): a model's weights, taken by name from a safetensors file with
// their shapes checked, so that a wrong, truncated or mismatched file fails on load with a clear
// InputError instead of producing wrong matches.
#pragma once

#include <torch/torch.h>

#include <set>
#include <string>
#include <vector>

#include "io/safetensors.h"

namespace matchloc::deep {

class Weights {
 public:
  // Reads and checks the file (io::SafetensorsFile); InputError(path, ...) when unusable.
  explicit Weights(const std::string& path);

  const std::string& path() const { return file_.path(); }
  bool contains(const std::string& name) const { return file_.contains(name); }

  // The float tensor `name` (float32, CPU, contiguous). InputError naming the file and tensor
  // when it is missing, not floating point or of another shape.
  torch::Tensor take(const std::string& name, const std::vector<int64_t>& shape);
  // Marks a tensor the model does not need (e.g. BatchNorm's num_batches_tracked) as used, if
  // present.
  void skip(const std::string& name);
  // InputError listing the tensors no take/skip asked for: a file of another model or variant
  // (strict loading, as PyTorch's load_state_dict(strict=True)).
  void expect_all_taken() const;

 private:
  io::SafetensorsFile file_;
  std::set<std::string> taken_;
};

}  // namespace matchloc::deep
