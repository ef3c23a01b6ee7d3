// deep/midas: monocular depth with MiDaS v2.1 small (Ranftl et al., TPAMI 2022;
// github.com/isl-org/MiDaS, model type midas_v21_small_256: MidasNet_small on an
// EfficientNet-Lite3 encoder), as the original's run.py runs it: RGB / 255 resized in double with
// INTER_CUBIC so that the longer side is 256 and both are multiples of 32 (640x480 -> 256x192,
// KITTI 1241x376 -> 256x64), ImageNet mean and std, the network, and its output resized back to
// the image with bicubic interpolation (align_corners=False).
//
// Output convention: MiDaS gives relative INVERSE depth (a disparity-like map: larger = nearer),
// known only up to an unknown scale and shift per image (affine-invariant training). It is not
// metric and not depth: to use it as depth, fit scale and shift (in inverse depth) against some
// metric reference first, then invert. The network's map is >= 0; the bicubic resize back to the
// image can overshoot slightly below 0 at edges, as run.py's does.
//
// Cost (Release, 2 LibTorch threads, OMP_WAIT_POLICY=PASSIVE): a 256x256 forward pass took
// 0.11-0.14 s of CPU time (0.2-0.45 s of wall time on a 2-core machine shared with other jobs);
// estimate() of a 640x480 image (a 256x192 pass) about 0.1 CPU s. With libgomp's default
// spinning, on that loaded machine the same pass cost 1-2 CPU s: see deep/runtime.h.
//
// Weights: a .safetensors of MidasNet_small's state dict (no prefix; 482 tensors, names and
// shapes checked, all required: scratch.refinenet4.resConfUnit1.* is checked but never runs, as
// in the original). The official checkpoint midas_v21_small_256.pt (release v2_1 of
// isl-org/MiDaS) is a plain state dict with exactly these names; convert it once with
//     tools/convert_weights.py midas_v21_small_256.pt midas_v21_small_256.safetensors
// which finds it as the top-level dict and strips nothing (the names start with "pretrained."
// or "scratch.", no common wrapper prefix), writing the float tensors and the int64
// num_batches_tracked counters (skipped on load) as stored. ../shared/models/midas-small-random
// holds only seeded random weights in this layout, on which the port is checked tensor for tensor
// against the original (tests/deep/midas_test.cc); their depth maps mean nothing.
#pragma once

#include <memory>
#include <opencv2/core.hpp>
#include <string>

namespace matchloc::deep {

namespace midas {
class Network;
}

class MidasDepth {
 public:
  // device: "cpu", or "cuda" where LibTorch has CUDA. InputError for a missing, truncated or
  // wrong (another model's: a missing, extra or misshapen tensor) weights file, naming the file
  // and tensor, or an unknown or unavailable device.
  explicit MidasDepth(const std::string& weights, const std::string& device = "cpu");
  ~MidasDepth();
  MidasDepth(MidasDepth&&) noexcept;
  MidasDepth& operator=(MidasDepth&&) noexcept;

  // The relative inverse depth (see above) of an 8-bit gray (replicated to RGB) or BGR image of
  // any size: CV_32F of the image's size. InputError("midas", ...) for an empty image, another
  // type, or one too elongated for the network (16:1 or more: its shorter side, scaled with the
  // longer to 256, rounds to 0 multiples of 32).
  cv::Mat estimate(const cv::Mat& image) const;

 private:
  std::unique_ptr<midas::Network> network_;
};

}  // namespace matchloc::deep
