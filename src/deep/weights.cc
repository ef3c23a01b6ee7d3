#include "deep/weights.h"

#include "core/error.h"

namespace matchloc::deep {
namespace {

std::string shape_text(const std::vector<int64_t>& shape) {
  std::string text = "[";
  for (std::size_t i = 0; i < shape.size(); ++i) text += (i ? ", " : "") + std::to_string(shape[i]);
  return text + "]";
}

}  // namespace

Weights::Weights(const std::string& path) : file_(path) {}

torch::Tensor Weights::take(const std::string& name, const std::vector<int64_t>& shape) {
  if (!file_.contains(name))
    throw InputError(file_.path(), "has no tensor '" + name + "' (weights of another model?)");
  const io::StoredTensor& stored = file_.tensor(name);
  if (stored.shape != shape)
    throw InputError(file_.path(), "tensor '" + name + "' has shape " + shape_text(stored.shape) +
                                       ", the model needs " + shape_text(shape));
  if (!stored.is_floating())
    throw InputError(file_.path(), "tensor '" + name + "' holds " + stored.dtype + ", not floats");
  std::vector<float> values = file_.read_floats(name);
  taken_.insert(name);
  return torch::from_blob(values.data(), shape, torch::kFloat32).clone();
}

void Weights::skip(const std::string& name) {
  if (file_.contains(name)) taken_.insert(name);
}

void Weights::expect_all_taken() const {
  std::string unused;
  int count = 0;
  for (const std::string& name : file_.names()) {
    if (taken_.count(name)) continue;
    if (count++ < 5) unused += (unused.empty() ? "" : ", ") + name;
  }
  if (count > 0)
    throw InputError(file_.path(), std::to_string(count) + " tensors the model does not have (" +
                                       unused + (count > 5 ? ", ..." : "") +
                                       "): weights of another model or variant?");
}

}  // namespace matchloc::deep
