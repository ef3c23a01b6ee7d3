#include "deep/raft/raft.h"

#include <cmath>
#include <stdexcept>

#include "core/error.h"
#include "deep/raft/raft_model.h"
#include "deep/runtime.h"
#include "matching/dis_matcher.h"
#include "matching/image_checks.h"

namespace matchloc::deep {
namespace {

using raft::CorrelationPyramid;
using raft::Encoding;
using raft::Network;
using raft::Padding;

constexpr int kMinimumPaddedSize = 128;  // 1/8 grid of 16 cells: level 3 of the pyramid is 2x2

// Everything a flow needs from an image of this size: the padding, and the check that the
// network can take it.
Padding padding_for(cv::Size image) {
  const Padding padding(image);
  const cv::Size padded = padding.padded(image);
  if (padded.width < kMinimumPaddedSize || padded.height < kMinimumPaddedSize)
    throw InputError("raft", "the image is " + std::to_string(image.width) + "x" +
                                 std::to_string(image.height) +
                                 ", raft needs at least 128x128 pixels after padding to 8");
  return padding;
}

struct RaftFrame final : FrameFeatures {
  FlowFrame grid;  // the image, mask and sampling grid, as the dis matcher keeps them
  Padding padding;
  Encoding encoding;
  RaftFrame(const cv::Mat& gray, const cv::Mat& mask, int grid_step)
      : padding(padding_for(gray.size())) {
    // Clones: the caller may reuse its buffers for the next frame.
    grid.gray = gray.clone();
    grid.mask = mask.clone();
    grid.grid_step = grid_step;
  }
  std::vector<cv::Point2f> locations() const override { return grid.locations(); }
};

void check_options(const RaftOptions& options) {
  if (options.weights.empty()) throw InputError("raft", "no weights file given");
  check_device(options.device, "raft");
  if (options.iterations < 1) throw InputError("raft", "iterations must be at least 1");
  if (options.backward_iterations < 0)
    throw InputError("raft", "backward iterations must be 0 (as many as forward) or more");
}

// The network with the options' iteration counts.
struct Runner {
  explicit Runner(const RaftOptions& options)
      : network(options.weights, torch::Device(options.device)),
        iterations(options.iterations),
        backward_iterations(options.backward_iterations > 0 ? options.backward_iterations
                                                            : options.iterations) {}

  Encoding encode(const cv::Mat& image, const Padding& padding, bool with_context) const {
    return network.encode(raft::image_tensor(image, padding, network.device()), with_context);
  }

  // The 1/8-grid flow from a to b.
  torch::Tensor forward(const Encoding& a, const Encoding& b) const {
    return network.flow(a, CorrelationPyramid(a.correlation, b.correlation), iterations);
  }

  Network network;
  int iterations, backward_iterations;
};

// The 1/8-grid flow upsampled (upflow8) and cropped to the image: CV_32FC2 of `image`'s size.
cv::Mat full_resolution(const torch::Tensor& low, const Padding& padding, cv::Size image) {
  const torch::Tensor up = raft::upflow8(low)[0]
                               .slice(1, padding.top, padding.top + image.height)
                               .slice(2, padding.left, padding.left + image.width)
                               .permute({1, 2, 0})
                               .contiguous()
                               .cpu();
  return cv::Mat(image.height, image.width, CV_32FC2, up.data_ptr<float>()).clone();
}

// upflow8's flow at image points: the bilinear (align_corners) field of the 1/8-grid flow,
// sampled there without upsampling the whole map. [N, 2] on the CPU.
torch::Tensor flow_at(const torch::Tensor& low, const std::vector<cv::Point2f>& points,
                      const Padding& padding, cv::Size padded) {
  std::vector<float> grid;
  grid.reserve(2 * points.size());
  for (const cv::Point2f& p : points) {
    grid.push_back(2.f * (p.x + static_cast<float>(padding.left)) /
                       static_cast<float>(padded.width - 1) -
                   1.f);
    grid.push_back(2.f * (p.y + static_cast<float>(padding.top)) /
                       static_cast<float>(padded.height - 1) -
                   1.f);
  }
  const auto count = static_cast<int64_t>(points.size());
  const torch::Tensor normalised =
      torch::from_blob(grid.data(), {1, 1, count, 2}, torch::kFloat32).to(low.device());
  return torch::grid_sampler(low, normalised, /*bilinear*/ 0, /*border*/ 1, /*align_corners=*/true)
      .mul(8)
      .view({2, count})
      .t()
      .contiguous()
      .cpu();
}

class RaftFlow final : public FlowEstimator {
 public:
  explicit RaftFlow(const RaftOptions& options) : runner_(options) {}
  std::string name() const override { return "raft"; }

  cv::Mat estimate(const cv::Mat& a, const cv::Mat& b) const override {
    for (const cv::Mat* image : {&a, &b})
      if (image->empty() || image->depth() != CV_8U ||
          (image->channels() != 1 && image->channels() != 3))
        throw std::invalid_argument("raft: the images must be 8-bit gray or BGR");
    if (a.size() != b.size()) throw std::invalid_argument("raft: the two images differ in size");
    const Padding padding = padding_for(a.size());
    c10::InferenceMode inference;
    const Encoding from = runner_.encode(a, padding, /*with_context=*/true);
    const Encoding to = runner_.encode(b, padding, /*with_context=*/false);
    return full_resolution(runner_.forward(from, to), padding, a.size());
  }

 private:
  Runner runner_;
};

class DenseRaftMatcher final : public RaftMatcher {
 public:
  DenseRaftMatcher(const RaftOptions& options, int grid_step, float fb_tolerance_px)
      : runner_(options),
        weights_(options.weights),
        grid_step_(grid_step),
        fb_tolerance_px_(fb_tolerance_px) {}

  std::string weights_file() const override { return weights_; }

  std::shared_ptr<const FrameFeatures> prepare(const cv::Mat& gray,
                                               const cv::Mat& mask) const override {
    check_image_and_mask(name(), gray, mask);
    auto frame = std::make_shared<RaftFrame>(gray, mask, grid_step_);
    c10::InferenceMode inference;
    frame->encoding = runner_.encode(gray, frame->padding, /*with_context=*/true);
    return frame;
  }

  std::vector<Match> match_with_flow(const FrameFeatures& a, const FrameFeatures& b,
                                     cv::Mat* flow_ab) const override {
    const auto& [fa, fb] = pair(a, b);
    c10::InferenceMode inference;
    const torch::Tensor forward = runner_.forward(fa.encoding, fb.encoding);
    const torch::Tensor backward = runner_.network.flow(
        fb.encoding, CorrelationPyramid(fb.encoding.correlation, fa.encoding.correlation),
        runner_.backward_iterations);
    if (flow_ab != nullptr) *flow_ab = full_resolution(forward, fa.padding, fa.grid.gray.size());

    const cv::Size size = fa.grid.gray.size(), padded = fa.padding.padded(size);
    const std::vector<cv::Point2f> points = fa.locations();
    if (points.empty()) return {};
    const torch::Tensor f = flow_at(forward, points, fa.padding, padded);
    const auto f_at = f.accessor<float, 2>();
    const cv::Rect2f inside(0.f, 0.f, static_cast<float>(size.width - 1),
                            static_cast<float>(size.height - 1));
    std::vector<Match> matches;
    std::vector<cv::Point2f> targets;
    for (std::size_t i = 0; i < points.size(); ++i) {
      const auto row = static_cast<int64_t>(i);
      const cv::Point2f q = points[i] + cv::Point2f(f_at[row][0], f_at[row][1]);
      if (!inside.contains(q)) continue;
      if (!fb.grid.mask.empty() && fb.grid.mask.at<uchar>(cvRound(q.y), cvRound(q.x)) == 0)
        continue;
      matches.push_back({points[i], q, 0.f, static_cast<int>(i), Match::kNoFeature});
      targets.push_back(q);
    }
    if (matches.empty()) return matches;
    const torch::Tensor g = flow_at(backward, targets, fb.padding, padded);
    const auto g_at = g.accessor<float, 2>();
    for (std::size_t i = 0; i < matches.size(); ++i) {
      const auto row = static_cast<int64_t>(i);
      const cv::Point2f round_trip =
          matches[i].b - matches[i].a + cv::Point2f(g_at[row][0], g_at[row][1]);
      const float error = std::hypot(round_trip.x, round_trip.y) / fb_tolerance_px_;
      matches[i].confidence = 1.f / (1.f + error * error);
    }
    return matches;
  }

  cv::Mat flow(const FrameFeatures& a, const FrameFeatures& b) const override {
    const auto& [fa, fb] = pair(a, b);
    c10::InferenceMode inference;
    return full_resolution(runner_.forward(fa.encoding, fb.encoding), fa.padding,
                           fa.grid.gray.size());
  }

 private:
  std::pair<const RaftFrame&, const RaftFrame&> pair(const FrameFeatures& a,
                                                     const FrameFeatures& b) const {
    const auto& fa = features_of<RaftFrame>(name(), a);
    const auto& fb = features_of<RaftFrame>(name(), b);
    if (fa.grid.gray.size() != fb.grid.gray.size())
      throw std::invalid_argument("raft: the two images differ in size");
    return {fa, fb};
  }

  Runner runner_;
  std::string weights_;
  int grid_step_;
  float fb_tolerance_px_;
};

}  // namespace

std::unique_ptr<FlowEstimator> make_raft_flow(const RaftOptions& options) {
  check_options(options);
  return std::make_unique<RaftFlow>(options);
}

std::unique_ptr<RaftMatcher> make_raft_matcher(const RaftOptions& options, int grid_step,
                                               float fb_tolerance_px) {
  check_options(options);
  if (grid_step < 1) throw InputError("raft", "the grid step must be at least 1 pixel");
  if (!(fb_tolerance_px > 0.f))
    throw InputError("raft", "the forward-backward tolerance must be positive");
  return std::make_unique<DenseRaftMatcher>(options, grid_step, fb_tolerance_px);
}

}  // namespace matchloc::deep
