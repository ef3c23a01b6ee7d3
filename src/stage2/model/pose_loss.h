// The refiner's training loss, mimicking the evaluation metrics (paper, "Pose representation"):
// L_r = 2 arccos(|q . q_gt|) with arccos extended linearly on [1 - eps, 1] (tangent at 1 - eps,
// so the gradient stays finite where q = +-q_gt), L_t = |t - t_gt|_2 (or relative to |t_gt|, see
// PoseLossOptions), total = L_t + beta L_r.
// Being the tangent, the extension is not 0 at 1: L_r(q = q_gt) = 2 (acos(a) - eps / sqrt(1 -
// a^2)) with a = 1 - eps, about sqrt(2 eps) (1.4e-3 rad for eps = 1e-6), a constant offset with
// no effect on the gradient.
// Works in any floating dtype (the gradient test uses double).
#pragma once

#include <torch/torch.h>

#include "stage2/model/refiner_options.h"

namespace matchloc::stage2 {

// arccos(x) for x < 1 - eps, else arccos(a) - (x - a) / sqrt(1 - a^2) with a = 1 - eps
// (also for x > 1, where rounding may put |q . q_gt|).
torch::Tensor extended_arccos(const torch::Tensor& x, double eps);

struct PoseLoss {
  torch::Tensor translation;  // mean over the batch of L_t (scalar)
  torch::Tensor rotation;     // mean over the batch of L_r (scalar), radians
  torch::Tensor total;        // translation + beta * rotation
};

// t, t_gt [B, 3]; q, q_gt [B, 4] unit quaternions (either component order, the same for both).
PoseLoss pose_loss(const torch::Tensor& t, const torch::Tensor& q, const torch::Tensor& t_gt,
                   const torch::Tensor& q_gt, const PoseLossOptions& options = {});

}  // namespace matchloc::stage2
