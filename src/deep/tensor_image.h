// Internal to deep/ (LibTorch): images in and out of tensors without needless copies.
#pragma once

#include <torch/torch.h>

#include <opencv2/core.hpp>

namespace matchloc::deep {

// An 8-bit gray image as float [1, 1, H, W] with values gray / 255 (the input of LoFTR and
// XFeat), converted in one pass straight from the image's memory (any row stride).
torch::Tensor gray_to_tensor(const cv::Mat& gray, const torch::Device& device = torch::kCPU);

// The mask (8-bit, non-zero where features are allowed; empty: everywhere) as a bool [H, W]
// tensor, or an undefined tensor when empty.
torch::Tensor mask_to_tensor(const cv::Mat& mask, const torch::Device& device = torch::kCPU);

// A float [H, W] CPU tensor as a cv::Mat sharing its memory (valid while the tensor lives).
cv::Mat tensor_as_mat(const torch::Tensor& plane);

}  // namespace matchloc::deep
