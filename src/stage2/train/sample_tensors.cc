#include "stage2/train/sample_tensors.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "stage2/model/quaternion.h"

namespace matchloc::stage2 {

void InputOptions::validate() const {
  if (!(std::isfinite(dt_scale) && dt_scale > 0))
    throw InputError("input options", "dt_scale must be positive");
}

std::string InputOptions::to_json() const {
  nlohmann::json j;
  j["color"] = color;
  j["flow_validity_channel"] = flow_validity_channel;
  j["dt_scale"] = dt_scale;
  return j.dump(2);
}

InputOptions InputOptions::from_json(const std::string& text, const std::string& where) {
  InputOptions o;
  try {
    const auto j = nlohmann::json::parse(text);
    for (const auto& [key, value] : j.items()) {
      if (key == "color")
        o.color = value.get<bool>();
      else if (key == "flow_validity_channel")
        o.flow_validity_channel = value.get<bool>();
      else if (key == "dt_scale")
        o.dt_scale = value.get<double>();
      else
        throw InputError(where, "unknown input option \"" + key + "\"");
    }
  } catch (const nlohmann::json::exception& e) {
    throw InputError(where, std::string("bad input options: ") + e.what());
  }
  o.validate();
  return o;
}

int input_channels(const InputOptions& options) {
  return 2 * options.image_channels() + 2 + 2 + (options.flow_validity_channel ? 1 : 0) + 1;
}

void check_compatible(const RefinerOptions& refiner, const InputOptions& input) {
  if (refiner.in_channels != input_channels(input))
    throw InputError("refiner options", "in_channels is " + std::to_string(refiner.in_channels) +
                                            " but the input options stack " +
                                            std::to_string(input_channels(input)) + " channels");
  if (refiner.image_channels != input.image_channels())
    throw InputError("refiner options",
                     "image_channels is " + std::to_string(refiner.image_channels) +
                         " but the input options give " + std::to_string(input.image_channels()));
}

namespace {

// A continuous CV_32F single-channel Mat into channel c of out [C, H, W].
void put_channel(torch::Tensor& out, int64_t c, const cv::Mat& m) {
  cv::Mat cont = m.isContinuous() ? m : m.clone();
  out[c].copy_(torch::from_blob(cont.data, {cont.rows, cont.cols}, torch::kFloat32));
}

int put_image(torch::Tensor& out, int c, const cv::Mat& image, int channels) {
  cv::Mat converted;
  if (channels == 1 && image.channels() == 3)
    cv::cvtColor(image, converted, cv::COLOR_BGR2GRAY);
  else if (channels == 3 && image.channels() == 1)
    cv::cvtColor(image, converted, cv::COLOR_GRAY2BGR);
  else
    converted = image;
  cv::Mat f;
  converted.convertTo(f, CV_32F, 1.0 / 255.0);
  std::vector<cv::Mat> planes;
  cv::split(f, planes);
  for (const auto& p : planes) put_channel(out, c++, p);
  return c;
}

cv::Mat normalised_depth(const cv::Mat& depth) {
  std::vector<float> known;
  known.reserve(depth.total());
  for (int y = 0; y < depth.rows; ++y)
    for (int x = 0; x < depth.cols; ++x) {
      const float d = depth.at<float>(y, x);
      if (std::isfinite(d) && d > 0) known.push_back(d);
    }
  cv::Mat out(depth.size(), CV_32F, cv::Scalar(0));
  if (known.empty()) return out;
  const auto mid = known.begin() + known.size() / 2;
  std::nth_element(known.begin(), mid, known.end());
  const float median = *mid;
  for (int y = 0; y < depth.rows; ++y)
    for (int x = 0; x < depth.cols; ++x) {
      const float d = depth.at<float>(y, x);
      if (std::isfinite(d) && d > 0) out.at<float>(y, x) = d / median;
    }
  return out;
}

torch::Tensor vector_tensor(const double* values, int64_t n) {
  auto t = torch::empty({n}, torch::kFloat32);
  for (int64_t i = 0; i < n; ++i) t[i] = static_cast<float>(values[i]);
  return t;
}

}  // namespace

NetworkInput to_network_input(const PairSample& sample, const InputOptions& options) {
  options.validate();
  validate(sample, "training pair");
  const int h = sample.image_a.rows, w = sample.image_a.cols;
  const int ic = options.image_channels();
  auto inputs = torch::zeros({input_channels(options), h, w}, torch::kFloat32);
  int c = put_image(inputs, 0, sample.image_a, ic);
  c = put_image(inputs, c, sample.image_b, ic);
  put_channel(inputs, c++, normalised_depth(sample.depth_a));
  put_channel(inputs, c++, normalised_depth(sample.depth_b));
  cv::Mat fx(h, w, CV_32F), fy(h, w, CV_32F), valid(h, w, CV_32F);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const cv::Vec2f f = sample.flow.at<cv::Vec2f>(y, x);
      const bool known = flow_known(f);
      fx.at<float>(y, x) = known ? f[0] / static_cast<float>(w) : 0.f;
      fy.at<float>(y, x) = known ? f[1] / static_cast<float>(w) : 0.f;
      valid.at<float>(y, x) = known ? 1.f : 0.f;
    }
  put_channel(inputs, c++, fx);
  put_channel(inputs, c++, fy);
  if (options.flow_validity_channel) put_channel(inputs, c++, valid);
  inputs[c++].fill_(static_cast<float>(sample.dt / options.dt_scale));

  NetworkInput out;
  out.inputs = inputs;
  const PoseVector s = pose_vector_from_pose(sample.stage1);
  const PoseVector g = pose_vector_from_pose(sample.target);
  out.stage1_pose = vector_tensor(s.data(), 7);
  out.t_gt = vector_tensor(g.data(), 3);
  out.q_gt = vector_tensor(g.data() + 3, 4);
  return out;
}

NetworkInput stack_batch(const std::vector<NetworkInput>& items) {
  if (items.empty()) throw InputError("batch", "no samples");
  std::vector<torch::Tensor> x, p, t, q;
  for (const auto& item : items) {
    if (item.inputs.sizes() != items.front().inputs.sizes())
      throw InputError("batch", "the samples' input sizes differ (resize them alike)");
    x.push_back(item.inputs);
    p.push_back(item.stage1_pose);
    t.push_back(item.t_gt);
    q.push_back(item.q_gt);
  }
  return {torch::stack(x), torch::stack(p), torch::stack(t), torch::stack(q)};
}

}  // namespace matchloc::stage2
