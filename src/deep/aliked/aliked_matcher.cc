#include "core/error.h"
#include "deep/aliked/aliked.h"
#include "deep/aliked/aliked_net.h"
#include "deep/keypoint_features.h"
#include "deep/runtime.h"
#include "deep/tensor_image.h"
#include "matching/image_checks.h"

namespace matchloc::deep {
namespace {

const AlikedOptions& validated(const AlikedOptions& options) {
  if (options.weights.empty())
    throw InputError("aliked", "no weights file given (aliked-" + options.variant +
                                   ".safetensors, see ../shared/models/aliked-" + options.variant +
                                   ")");
  if (!(options.score_threshold > 0.f && options.score_threshold < 1.f))
    throw InputError("aliked", "the score threshold must be in (0, 1)");
  if (options.max_keypoints < 1) throw InputError("aliked", "max_keypoints must be positive");
  if (options.top_k == 0 || options.top_k < -1)
    throw InputError("aliked", "top_k must be positive, or -1 for the score threshold");
  if (!(options.min_similarity >= -1.f && options.min_similarity <= 1.f))
    throw InputError("aliked", "the minimum similarity must be in [-1, 1]");
  check_device(options.device, "aliked");
  return options;
}

class AlikedMatcher final : public Matcher {
 public:
  explicit AlikedMatcher(const AlikedOptions& options)
      : options_(validated(options)),
        device_(options.device),
        net_(options.weights, options.variant, device_),
        detection_{options.score_threshold, options.max_keypoints, options.top_k} {}

  std::string name() const override { return "aliked-" + options_.variant; }
  std::string weights_file() const override { return options_.weights; }

  std::shared_ptr<const FrameFeatures> prepare(const cv::Mat& gray,
                                               const cv::Mat& mask) const override {
    check_image_and_mask(name(), gray, mask);
    c10::InferenceMode inference;
    const aliked::Extracted extracted =
        net_.extract(gray_to_tensor(gray, device_), detection_, mask_to_tensor(mask, device_));
    auto features = std::make_shared<LearnedKeypoints>();
    const int64_t n = extracted.keypoints.size(0);
    const auto xy = extracted.keypoints.accessor<float, 2>();
    features->keypoints.reserve(static_cast<std::size_t>(n));
    for (int64_t i = 0; i < n; ++i) features->keypoints.emplace_back(xy[i][0], xy[i][1]);
    const float* scores = extracted.scores.contiguous().data_ptr<float>();
    features->scores.assign(scores, scores + n);
    features->descriptors = extracted.descriptors;
    return features;
  }

  std::vector<Match> match(const FrameFeatures& a, const FrameFeatures& b) const override {
    c10::InferenceMode inference;
    return match_mutual_nearest(features_of<LearnedKeypoints>(name(), a),
                                features_of<LearnedKeypoints>(name(), b), options_.min_similarity);
  }

 private:
  AlikedOptions options_;
  torch::Device device_;
  aliked::AlikedNet net_;
  aliked::DetectionOptions detection_;
};

}  // namespace

std::unique_ptr<Matcher> make_aliked_matcher(const AlikedOptions& options) {
  return std::make_unique<AlikedMatcher>(options);
}

}  // namespace matchloc::deep
