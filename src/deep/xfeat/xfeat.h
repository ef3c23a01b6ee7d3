// deep/xfeat: XFeat (Potje et al., CVPR 2024), sparse keypoints with 64-d descriptors matched as
// mutual nearest neighbours, as the original detectAndCompute + match_xfeat.
//
// Two matchers run the same network and one post-processing:
//   "xfeat"       LibTorch with xfeat.safetensors, any image size (resized to multiples of 32
//                 and the keypoints scaled back, as the original does), CPU or CUDA;
//   "xfeat-onnx"  OpenCV's cv::dnn with xfeat.onnx, whose export is fixed at 640x480 (CPU).
// Either one's prepare() runs the network, the keypoint selection and the descriptors once per
// frame; match() is one similarity GEMM and its row and column arg-max. Both give the original's
// keypoints and matches (tests/deep/xfeat_test.cc). On a CPU LibTorch's network is the faster
// of the two, so "xfeat" is the one to use at any size: at 640x480 it took 34 ms of CPU time on
// one thread against cv::dnn's 60 ms (Release build).
#pragma once

#include <memory>
#include <string>

#include "matching/matcher.h"

namespace matchloc::deep {

struct XFeatOptions {
  // xfeat: the .safetensors of the original XFeatModel state dict; xfeat-onnx: the .onnx export.
  std::string weights;
  std::string device = "cpu";  // xfeat: "cpu" or "cuda"; xfeat-onnx: "cpu"
  int top_k = 4096;            // keypoints kept per image, the strongest first
  float detection_threshold = 0.05f;
  // Matches whose cosine similarity is below this are dropped; -1: none (match_xfeat's rule;
  // the original's match() defaults to 0.82).
  float min_cosine = -1.f;
};

// InputError for a missing, wrong (another model's) or truncated weights file, or bad options.
std::unique_ptr<Matcher> make_xfeat_matcher(const XFeatOptions& options);
// Its prepare() throws InputError for an image that is not 640x480.
std::unique_ptr<Matcher> make_xfeat_onnx_matcher(const XFeatOptions& options);

}  // namespace matchloc::deep
