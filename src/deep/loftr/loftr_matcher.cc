#include <torch/torch.h>

#include <cmath>

#include "core/error.h"
#include "deep/loftr/cell_tracking.h"
#include "deep/loftr/loftr.h"
#include "deep/loftr/loftr_net.h"
#include "deep/runtime.h"
#include "deep/tensor_image.h"
#include "matching/image_checks.h"

namespace matchloc::deep {
namespace {

using loftr::CellGrid;
using loftr::Net;

constexpr float kCoarseThreshold = 0.01f, kFullThreshold = 0.2f;

struct LoftrFrame final : FrameFeatures {
  CellGrid grid;
  torch::Tensor tokens;  // [1, cells, d_model], positional encoding added
  torch::Tensor fine;    // loftr with refinement: [1, fine_dim, hf, wf]
  cv::Mat mask;
  loftr::TrackingFrame tracking;  // loftr-coarse with refinement

  std::vector<cv::Point2f> locations() const override {
    std::vector<cv::Point2f> centres;
    for (int token = 0; token < grid.size.area(); ++token) centres.push_back(grid.centre(token));
    return centres;
  }
};

bool allowed(const cv::Mat& mask, const cv::Point2f& p) {
  if (mask.empty()) return true;
  const int x = cvRound(p.x), y = cvRound(p.y);
  return x >= 0 && y >= 0 && x < mask.cols && y < mask.rows && mask.at<unsigned char>(y, x) != 0;
}

std::vector<int64_t> to_vector(const torch::Tensor& ids) {
  const torch::Tensor cpu = ids.to(torch::kCPU, torch::kInt64).contiguous();
  return {cpu.data_ptr<int64_t>(), cpu.data_ptr<int64_t>() + cpu.numel()};
}

class LoftrMatcher final : public Matcher {
 public:
  explicit LoftrMatcher(const LoftrOptions& options)
      : options_(checked(options)),
        name_(name_of(options.variant)),
        net_(options.variant == LoftrVariant::coarse ? loftr::NetConfig::coarse_student()
                                                     : loftr::NetConfig::outdoor(),
             options.weights, torch::Device(options.device)),
        confidence_exponent_(std::log(0.5) / std::log(static_cast<double>(options_.threshold))) {}

  std::string name() const override { return name_; }
  std::string weights_file() const override { return options_.weights; }

  std::shared_ptr<const FrameFeatures> prepare(const cv::Mat& gray,
                                               const cv::Mat& mask) const override {
    check_image_and_mask(name_, gray, mask);
    auto frame = std::make_shared<LoftrFrame>();
    frame->grid.cell = net_.config().coarse_stride();
    frame->grid.size = {gray.cols / frame->grid.cell, gray.rows / frame->grid.cell};
    if (frame->grid.size.empty())
      throw InputError(name_, "an image of " + std::to_string(gray.cols) + "x" +
                                  std::to_string(gray.rows) + " is smaller than one " +
                                  std::to_string(frame->grid.cell) + "-pixel cell");
    const cv::Rect crop(cv::Point(), frame->grid.size * frame->grid.cell);
    frame->mask = mask.clone();

    c10::InferenceMode inference;
    const Net::Features features = net_.backbone(gray_to_tensor(gray(crop), net_.device()));
    frame->tokens = Net::tokens(net_.add_position_encoding(features.coarse));
    if (options_.refine && net_.config().fine_level) frame->fine = features.fine;
    if (options_.refine && !net_.config().fine_level)
      frame->tracking = loftr::make_tracking_frame(gray, mask, frame->grid);
    return frame;
  }

  std::vector<Match> match(const FrameFeatures& a, const FrameFeatures& b) const override {
    const auto& frame_a = features_of<LoftrFrame>(name_, a);
    const auto& frame_b = features_of<LoftrFrame>(name_, b);
    const CellGrid &grid_a = frame_a.grid, &grid_b = frame_b.grid;

    c10::InferenceMode inference;
    torch::Tensor f0 = frame_a.tokens, f1 = frame_b.tokens;
    net_.transform(f0, f1);
    const torch::Tensor conf = net_.dual_softmax(net_.similarity(f0, f1));
    const loftr::CoarseMatches coarse =
        Net::match_coarse(conf, {grid_a.size.height, grid_a.size.width},
                          {grid_b.size.height, grid_b.size.width}, options_.threshold);
    const std::vector<int64_t> i = to_vector(coarse.i), j = to_vector(coarse.j);
    const torch::Tensor coarse_conf = coarse.conf.to(torch::kCPU, torch::kFloat32).contiguous();
    const float* conf_of = coarse_conf.data_ptr<float>();
    std::vector<loftr::CellMatch> cells;
    for (std::size_t m = 0; m < i.size(); ++m) cells.push_back({i[m], j[m], conf_of[m]});

    std::vector<Match> matches;
    if (options_.refine && net_.config().fine_level && !cells.empty()) {
      loftr::FineWindows windows =
          net_.fine_preprocess(frame_a.fine, frame_b.fine, f0, f1, coarse.i, coarse.j);
      net_.fine_transform(windows);
      const torch::Tensor offset =
          net_.fine_offset_px(net_.fine_expectation(windows)).cpu().contiguous();
      const auto shift = offset.accessor<float, 2>();
      // As the original: the fine window is centred on the cell's top-left pixel.
      for (std::size_t m = 0; m < cells.size(); ++m) {
        const auto row = static_cast<int64_t>(m);
        matches.push_back({grid_a.corner(cells[m].i),
                           grid_b.corner(cells[m].j) + cv::Point2f(shift[row][0], shift[row][1]),
                           cells[m].confidence, static_cast<int>(cells[m].i), Match::kNoFeature});
      }
    } else if (options_.refine && !net_.config().fine_level) {
      matches = loftr::track_cells(frame_a.tracking, grid_a, frame_b.tracking, grid_b, cells);
    } else {
      for (const loftr::CellMatch& cell : cells)
        matches.push_back({grid_a.centre(cell.i), grid_b.centre(cell.j), cell.confidence,
                           static_cast<int>(cell.i), static_cast<int>(cell.j)});
    }

    std::vector<Match> kept;
    for (Match& match : matches) {
      if (!allowed(frame_a.mask, match.a) || !allowed(frame_b.mask, match.b)) continue;
      match.confidence = static_cast<float>(std::pow(match.confidence, confidence_exponent_));
      kept.push_back(match);
    }
    return kept;
  }

 private:
  static std::string name_of(LoftrVariant variant) {
    return variant == LoftrVariant::coarse ? "loftr-coarse" : "loftr";
  }

  // The options checked, with the variant's default threshold in place of 0.
  static LoftrOptions checked(LoftrOptions options) {
    const std::string name = name_of(options.variant);
    check_device(options.device, name);
    if (options.threshold == 0.f)
      options.threshold =
          options.variant == LoftrVariant::coarse ? kCoarseThreshold : kFullThreshold;
    if (!(options.threshold > 0.f && options.threshold < 1.f))
      throw InputError(name,
                       "threshold " + std::to_string(options.threshold) + " is outside (0, 1)");
    if (options.weights.empty()) throw InputError(name, "no weights file given");
    return options;
  }

  LoftrOptions options_;
  std::string name_;
  Net net_;
  double confidence_exponent_;  // conf^e is 0.5 at the threshold
};

}  // namespace

std::unique_ptr<Matcher> make_loftr_matcher(const LoftrOptions& options) {
  return std::make_unique<LoftrMatcher>(options);
}

std::string default_loftr_weights(LoftrVariant variant) {
  return variant == LoftrVariant::coarse ? "coarse-loftr/coarse_loftr.safetensors"
                                         : "loftr-outdoor/outdoor_ds.safetensors";
}

}  // namespace matchloc::deep
