#include "stage2/augment/photometric.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "core/error.h"
#include "stage2/augment/option_checks.h"

namespace matchloc::stage2 {
namespace {

constexpr double kPi = 3.14159265358979323846;

void check(const RandomEffect& effect, double lo, double hi, const std::string& name) {
  checks::probability(effect.probability, "photometric." + name + ".probability");
  checks::range(effect.min, effect.max, lo, hi, "photometric." + name);
}

double uniform(std::mt19937& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}

bool happens(std::mt19937& rng, double probability) { return uniform(rng, 0, 1) < probability; }

// Whether `effect` happens and, when it does, its strength.
bool draw(std::mt19937& rng, const RandomEffect& effect, double& strength) {
  if (!happens(rng, effect.probability)) return false;
  strength = uniform(rng, effect.min, effect.max);
  return true;
}

// A soft mask in [0, 1] of one star-shaped polygon: vertices at sorted random angles around a
// random centre, so the outline never crosses itself.
cv::Mat shadow_mask(const cv::Size& size, std::mt19937& rng) {
  const double shorter = std::min(size.width, size.height);
  const cv::Point2d centre(uniform(rng, 0, size.width), uniform(rng, 0, size.height));
  const int vertices = std::uniform_int_distribution<int>(3, 7)(rng);
  std::vector<double> angles(vertices);
  for (double& angle : angles) angle = uniform(rng, 0, 2 * kPi);
  std::sort(angles.begin(), angles.end());
  std::vector<cv::Point> polygon;
  for (double angle : angles) {
    const double radius = uniform(rng, 0.15, 0.6) * shorter;
    polygon.emplace_back(cvRound(centre.x + radius * std::cos(angle)),
                         cvRound(centre.y + radius * std::sin(angle)));
  }
  cv::Mat mask(size, CV_32F, cv::Scalar(0));
  cv::fillPoly(mask, std::vector<std::vector<cv::Point>>{polygon}, cv::Scalar(1), cv::LINE_AA);
  // Penumbrae from sharp to a few percent of the image.
  const double edge_sigma = uniform(rng, 0.5, 0.03 * shorter);
  cv::GaussianBlur(mask, mask, cv::Size(0, 0), edge_sigma);
  return mask;
}

}  // namespace

void PhotometricOptions::validate() const {
  check(brightness, -1, 1, "brightness");
  check(contrast, 0, 10, "contrast");
  check(gamma, 0.05, 20, "gamma");
  check(noise, 0, 255, "noise");
  check(blur, 0.01, 50, "blur");
  check(shadow, 0, 1, "shadow");
  if (max_shadows < 1 || max_shadows > 32)
    throw InputError(checks::kWhere, "photometric.max_shadows must be in [1, 32]");
}

cv::Mat photometric(const cv::Mat& image, const PhotometricOptions& options, std::mt19937& rng) {
  options.validate();
  if (image.type() != CV_8UC1 && image.type() != CV_8UC3)
    throw InputError("photometric",
                     "the image must be CV_8UC1 or CV_8UC3, not " + cv::typeToString(image.type()));
  cv::Mat work;
  image.convertTo(work, CV_32F);
  double strength = 0;
  if (draw(rng, options.brightness, strength)) work += cv::Scalar::all(255 * strength);
  if (draw(rng, options.contrast, strength)) {
    const cv::Scalar mean = cv::mean(work);
    double grey = 0;
    for (int c = 0; c < work.channels(); ++c) grey += mean[c] / work.channels();
    work = (work - cv::Scalar::all(grey)) * strength + cv::Scalar::all(grey);
  }
  if (draw(rng, options.gamma, strength)) {
    cv::max(work, 0, work);
    cv::min(work, 255, work);
    cv::pow(work * (1.0 / 255), strength, work);
    work *= 255;
  }
  if (draw(rng, options.shadow, strength)) {
    const int shadows = std::uniform_int_distribution<int>(1, options.max_shadows)(rng);
    cv::Mat light(work.size(), CV_32F, cv::Scalar(1));
    for (int k = 0; k < shadows; ++k) {
      const double darkness =
          k == 0 ? strength : uniform(rng, options.shadow.min, options.shadow.max);
      light = light.mul(1 - darkness * shadow_mask(work.size(), rng));
    }
    std::vector<cv::Mat> planes;
    cv::split(work, planes);
    for (cv::Mat& plane : planes) plane = plane.mul(light);
    cv::merge(planes, work);
  }
  if (draw(rng, options.blur, strength)) cv::GaussianBlur(work, work, cv::Size(0, 0), strength);
  if (draw(rng, options.noise, strength) && strength > 0) {
    cv::Mat noise(work.size(), work.type());
    const std::uint64_t high = rng(), low = rng();  // in this order on every compiler
    cv::RNG noise_rng(high << 32 | low);
    noise_rng.fill(noise, cv::RNG::NORMAL, cv::Scalar::all(0), cv::Scalar::all(strength));
    work += noise;
  }
  cv::Mat out;
  work.convertTo(out, image.type());  // rounds and saturates to [0, 255]
  return out;
}

void photometric(PairSample& sample, const PhotometricOptions& options, std::mt19937& rng) {
  validate(sample, "photometric");
  sample.image_a = photometric(sample.image_a, options, rng);
  sample.image_b = photometric(sample.image_b, options, rng);
}

}  // namespace matchloc::stage2
