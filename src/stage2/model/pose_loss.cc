#include "stage2/model/pose_loss.h"

#include <cmath>

#include "core/error.h"

namespace matchloc::stage2 {

torch::Tensor extended_arccos(const torch::Tensor& x, double eps) {
  const double a = 1.0 - eps;
  const torch::Tensor linear = std::acos(a) - (x - a) / std::sqrt(1.0 - a * a);
  // The clamp keeps the arccos branch finite (and its gradient zero) where it is not taken.
  return torch::where(x < a, torch::acos(x.clamp(-1.0, a)), linear);
}

PoseLoss pose_loss(const torch::Tensor& t, const torch::Tensor& q, const torch::Tensor& t_gt,
                   const torch::Tensor& q_gt, const PoseLossOptions& options) {
  options.validate();
  if (t.dim() != 2 || t.size(1) != 3 || q.dim() != 2 || q.size(1) != 4 ||
      t_gt.sizes() != t.sizes() || q_gt.sizes() != q.sizes() || q.size(0) != t.size(0))
    throw InputError("pose loss", "needs t, t_gt [B, 3] and q, q_gt [B, 4]");
  torch::Tensor error = (t - t_gt).norm(2, 1);
  if (options.relative_translation)
    error = error / t_gt.norm(2, 1).clamp_min(options.relative_floor_m);
  const torch::Tensor translation = error.mean();
  const torch::Tensor rotation = (2 * extended_arccos((q * q_gt).sum(1).abs(), options.eps)).mean();
  return {translation, rotation, translation + options.beta * rotation};
}

}  // namespace matchloc::stage2
