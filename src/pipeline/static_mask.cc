// Static regions are found by local normalised cross-correlation between pairs of frames taken
// far apart in time: a patch of the vehicle's body correlates with itself in every pair, a patch
// of the moving scene almost never. NCC ignores gain and (locally) gamma, so exposure changes do
// not matter; patches without texture (sky, saturated areas, flat paint) give no evidence either
// way and take the verdict of the textured surroundings.
#include "pipeline/static_mask.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <string>

#include "core/error.h"

namespace matchloc {
namespace {

std::string size_text(const cv::Mat& m) {
  return std::to_string(m.cols) + "x" + std::to_string(m.rows);
}

void check_frames(const std::vector<cv::Mat>& frames) {
  for (std::size_t i = 0; i < frames.size(); ++i) {
    if (frames[i].type() != CV_8UC1)
      throw InputError("static mask", "frame " + std::to_string(i) + " is not 8-bit grayscale");
    if (frames[i].size() != frames[0].size()) {
      throw InputError("static mask", "frame " + std::to_string(i) + " is " + size_text(frames[i]) +
                                          ", frame 0 is " + size_text(frames[0]));
    }
  }
}

// A frame at the working size with its local mean and deviation over the correlation window;
// `inverse_deviation` is 0 where the patch has too little texture to count.
struct Statistics {
  cv::Mat image, mean, inverse_deviation;  // CV_32F
};

Statistics local_statistics(const cv::Mat& gray, const cv::Size& working, int window,
                            double min_contrast) {
  Statistics s;
  cv::Mat small, square;
  cv::resize(gray, small, working, 0, 0, cv::INTER_AREA);
  small.convertTo(s.image, CV_32F);
  cv::boxFilter(s.image, s.mean, CV_32F, cv::Size(window, window));
  cv::boxFilter(s.image.mul(s.image), square, CV_32F, cv::Size(window, window));
  s.inverse_deviation.create(working, CV_32F);
  const auto threshold = static_cast<float>(min_contrast * min_contrast);
  for (int y = 0; y < working.height; ++y) {
    const float* m = s.mean.ptr<float>(y);
    const float* q = square.ptr<float>(y);
    float* inverse = s.inverse_deviation.ptr<float>(y);
    for (int x = 0; x < working.width; ++x) {
      const float variance = q[x] - m[x] * m[x];
      inverse[x] = variance > threshold ? 1.0f / std::sqrt(variance) : 0.0f;
    }
  }
  return s;
}

// Adds one frame pair's votes: evidence where both patches are textured, agreement where they
// also correlate.
void vote(const Statistics& a, const Statistics& b, int window, float min_correlation,
          cv::Mat& product, cv::Mat& evidence, cv::Mat& agreement) {
  cv::multiply(a.image, b.image, product);
  cv::boxFilter(product, product, CV_32F, cv::Size(window, window));
  for (int y = 0; y < product.rows; ++y) {
    const float* ab = product.ptr<float>(y);
    const float *ma = a.mean.ptr<float>(y), *mb = b.mean.ptr<float>(y);
    const float *ia = a.inverse_deviation.ptr<float>(y), *ib = b.inverse_deviation.ptr<float>(y);
    float* e = evidence.ptr<float>(y);
    float* g = agreement.ptr<float>(y);
    for (int x = 0; x < product.cols; ++x) {
      const float scale = ia[x] * ib[x];
      if (scale == 0) continue;
      e[x] += 1;
      if ((ab[x] - ma[x] * mb[x]) * scale > min_correlation) g[x] += 1;
    }
  }
}

// Components of `mask` that are large enough and touch the image border, holes filled.
cv::Mat keep_border_components(const cv::Mat& mask, double min_area, bool require_border) {
  cv::Mat labels, stats, centroids;
  const int count = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
  cv::Mat kept(mask.size(), CV_8U, cv::Scalar(0));
  for (int label = 1; label < count; ++label) {
    const int left = stats.at<int>(label, cv::CC_STAT_LEFT);
    const int top = stats.at<int>(label, cv::CC_STAT_TOP);
    const int width = stats.at<int>(label, cv::CC_STAT_WIDTH);
    const int height = stats.at<int>(label, cv::CC_STAT_HEIGHT);
    const bool at_border =
        left == 0 || top == 0 || left + width == mask.cols || top + height == mask.rows;
    if (stats.at<int>(label, cv::CC_STAT_AREA) >= min_area && (at_border || !require_border))
      kept.setTo(255, labels == label);
  }
  // Holes: background regions that do not reach the border.
  cv::Mat background = ~kept;
  cv::Mat padded;
  cv::copyMakeBorder(background, padded, 1, 1, 1, 1, cv::BORDER_CONSTANT, cv::Scalar(255));
  cv::floodFill(padded, cv::Point(0, 0), cv::Scalar(0));
  kept |= padded(cv::Rect(1, 1, mask.cols, mask.rows));
  return kept;
}

}  // namespace

cv::Mat detect_static_mask(const std::vector<cv::Mat>& gray_frames,
                           const StaticMaskOptions& options) {
  if (gray_frames.empty()) return {};
  check_frames(gray_frames);
  const cv::Size size = gray_frames[0].size();
  cv::Mat allowed(size, CV_8U, cv::Scalar(255));
  if (gray_frames.size() < 3) return allowed;

  const std::size_t samples =
      std::min<std::size_t>(gray_frames.size(), std::max(options.max_samples, 3));
  const double scale = std::min(1.0, static_cast<double>(options.working_width) / size.width);
  const cv::Size working(std::max(1, static_cast<int>(std::lround(size.width * scale))),
                         std::max(1, static_cast<int>(std::lround(size.height * scale))));
  std::vector<Statistics> frames;
  for (std::size_t s = 0; s < samples; ++s) {
    const std::size_t i = s * (gray_frames.size() - 1) / (samples - 1);
    frames.push_back(
        local_statistics(gray_frames[i], working, options.window, options.min_contrast));
  }

  // Votes over all pairs of samples.
  cv::Mat evidence(working, CV_32F, cv::Scalar(0)), agreement(working, CV_32F, cv::Scalar(0));
  cv::Mat product;
  for (std::size_t a = 0; a < frames.size(); ++a)
    for (std::size_t b = a + 1; b < frames.size(); ++b)
      vote(frames[a], frames[b], options.window, static_cast<float>(options.min_correlation),
           product, evidence, agreement);

  // The share of static votes over a neighbourhood, where there is enough evidence.
  const int region = std::max(3, working.width / 20) | 1;
  cv::Mat local_evidence, local_agreement;
  cv::boxFilter(evidence, local_evidence, CV_32F, cv::Size(region, region));
  cv::boxFilter(agreement, local_agreement, CV_32F, cv::Size(region, region));
  const double pairs = static_cast<double>(frames.size() * (frames.size() - 1) / 2);
  const cv::Mat share = local_agreement / (local_evidence + 1e-6);
  // Pixels with their own evidence keep their own verdict, which puts the outline where the
  // texture says rather than where the neighbourhood average crosses the threshold.
  const cv::Mat own_share = agreement / (evidence + 1e-6);
  const cv::Mat changing = (evidence >= std::max(3.0, options.min_evidence * pairs)) &
                           (own_share < options.min_static_share);
  cv::Mat candidate = (share > options.min_static_share) &
                      (local_evidence > options.min_evidence * pairs) & ~changing;
  const cv::Mat round = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(5, 5));
  cv::morphologyEx(candidate, candidate, cv::MORPH_OPEN, round);
  cv::morphologyEx(candidate, candidate, cv::MORPH_CLOSE, round);
  const cv::Mat found = keep_border_components(candidate, options.min_area * working.area(),
                                               options.require_border_contact);
  const int static_area = cv::countNonZero(found);
  if (static_area == 0 || static_area > options.max_area * working.area()) return allowed;

  cv::Mat full;
  cv::resize(found, full, size, 0, 0, cv::INTER_LINEAR);
  full = full > 127;
  const int margin = static_cast<int>(std::lround(options.margin * size.width));
  if (margin > 0) {
    cv::dilate(
        full, full,
        cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * margin + 1, 2 * margin + 1)));
  }
  allowed.setTo(0, full);
  return allowed;
}

}  // namespace matchloc
