// Rendering frames of a synthetic sequence: camera rays through the city, the car's hood,
// edge anti-aliasing, exposure and sensor noise; and the ground-truth flow between frames.
#include <algorithm>
#include <array>
#include <cmath>
#include <optional>

#include "synth/noise.h"
#include "synth/scene.h"
#include "synth/synth.h"

namespace matchloc::synth {
namespace {

constexpr std::uint32_t kBodySurface = 1;

// The hood, fixed in the camera frame (it moves with the camera): the surface y = a + b z
// (y down), up to a rounded front edge, with the windscreen's cowl and wipers nearest the
// camera.
struct Hood {
  double a = 0.5, b = 0.05, half_width = 1.0, front = 1.8, front_curve = 0.45, cowl = 1.12;

  // Depth of the hood along the camera ray (x, y, 1), or 0 where the ray misses it.
  double depth(double x, double y) const {
    if (y <= b) return 0;
    const double z = a / (y - b);
    const double lateral = x * z / half_width;
    if (std::abs(lateral) > 1 || z > front - front_curve * lateral * lateral) return 0;
    return z;
  }

  cv::Vec3f color(double x, double z, double footprint) const {
    const double lateral = x * z;  // metres from the car's centre line
    if (z < cowl) {
      cv::Vec3f cowl_color(0.05f, 0.05f, 0.055f);
      for (const double wiper : {-0.45, 0.35}) {  // two blades lying across the cowl
        const double along = lateral - wiper - 0.5 * (z - 1.0);
        cowl_color = mix_to(cowl_color, cv::Vec3f(0.015f, 0.015f, 0.015f),
                            coverage(along, -0.02, 0.02, footprint) *
                                coverage(lateral, wiper - 0.4, wiper + 0.4, footprint));
      }
      return cowl_color;
    }
    const float flakes = fractal_noise(lateral, z, 0.4, 9, footprint, 0xb0d7U);
    cv::Vec3f paint = cv::Vec3f(0.10f, 0.14f, 0.26f) * (1.0f + 0.35f * flakes);
    // A fixed reflection of the sky: a soft diagonal streak and a brighter far end.
    const double streak = (lateral + 0.35 - 0.3 * (z - cowl)) / 0.16;
    paint += cv::Vec3f(0.32f, 0.34f, 0.38f) * static_cast<float>(std::exp(-streak * streak));
    paint += cv::Vec3f(0.12f, 0.13f, 0.15f) * static_cast<float>((z - cowl) / (front - cowl));
    for (const double crease : {-0.32, 0.32}) {
      paint = mix_to(paint, cv::Vec3f(0.45f, 0.5f, 0.6f),
                     0.8f * coverage(lateral, crease - 0.012, crease + 0.012, footprint));
      paint = mix_to(paint, cv::Vec3f(0.03f, 0.04f, 0.07f),
                     0.8f * coverage(lateral, crease + 0.012, crease + 0.035, footprint));
    }
    const double emblem = std::hypot(lateral, z - (front - 0.16));
    paint = mix_to(paint, cv::Vec3f(0.8f, 0.8f, 0.82f), coverage(emblem, 0.05, 0.07, footprint));
    const double to_edge =
        front - front_curve * (lateral / half_width) * (lateral / half_width) - z;
    return mix_to(paint, cv::Vec3f(0.55f, 0.58f, 0.62f), coverage(to_edge, 0.0, 0.03, footprint));
  }

  static cv::Vec3f mix_to(const cv::Vec3f& a, const cv::Vec3f& b, float t) {
    return a + (b - a) * t;
  }
};

struct Sample {
  cv::Vec3f color;
  float depth = 0;
  std::uint32_t surface = 0;
};

}  // namespace

struct Renderer::Impl {
  SynthOptions options;
  Camera camera;
  Hood hood;
  cv::Mat body_mask;
  // The body's pixel-centre samples, the same in every frame: rendered once.
  std::vector<Sample> body;

  // The body seen at image point (u, v), if it covers it.
  std::optional<Sample> body_sample(double u, double v) const {
    if (!options.vehicle_body) return std::nullopt;
    const double x = (u - camera.cx) / camera.fx, y = (v - camera.cy) / camera.fy;
    const double z = hood.depth(x, y);
    if (z <= 0) return std::nullopt;
    const double footprint = 3.0 * z / camera.fx;
    return Sample{hood.color(x, z, footprint), static_cast<float>(z), kBodySurface};
  }

  Sample sample(const CityView& city, const Pose& scene_from_camera, double u, double v) const {
    if (const std::optional<Sample> on_body = body_sample(u, v)) return *on_body;
    const double x = (u - camera.cx) / camera.fx, y = (v - camera.cy) / camera.fy;
    const Eigen::Vector3d direction = scene_from_camera.R * Eigen::Vector3d(x, y, 1.0);
    const SurfaceSample s = city.trace(scene_from_camera.t, direction, 1.0 / camera.fx);
    return {s.color, static_cast<float>(s.depth), s.surface};
  }
};

Renderer::Renderer(const SynthOptions& options) : impl_(std::make_unique<Impl>()) {
  options.validate();
  impl_->options = options;
  impl_->camera = synth_camera(options);
  impl_->body_mask = cv::Mat(options.height, options.width, CV_8U, cv::Scalar(0));
  if (options.vehicle_body) {
    impl_->body.resize(static_cast<std::size_t>(options.width) * options.height);
    for (int v = 0; v < options.height; ++v) {
      for (int u = 0; u < options.width; ++u) {
        if (const std::optional<Sample> s = impl_->body_sample(u, v)) {
          impl_->body[static_cast<std::size_t>(v) * options.width + u] = *s;
          impl_->body_mask.at<std::uint8_t>(v, u) = 255;
        }
      }
    }
  }
}

Renderer::~Renderer() = default;
Renderer::Renderer(Renderer&&) noexcept = default;
Renderer& Renderer::operator=(Renderer&&) noexcept = default;

const cv::Mat& Renderer::body_mask() const { return impl_->body_mask; }

RenderedFrame Renderer::render(const SynthSequence& sequence, std::size_t index) const {
  const Impl& r = *impl_;
  const SynthFrame& frame = sequence.frames.at(index);
  const Pose scene_from_camera = sequence.scene_from_world * frame.world_from_camera;
  const CityView city(r.options.seed, scene_from_camera.t.head<2>());
  const int width = r.options.width, height = r.options.height;

  // pixel = 255 * (gain * radiance)^gamma, through a table, plus sensor noise.
  constexpr int kLevels = 4096;
  std::array<float, kLevels + 1> response{};
  for (int k = 0; k <= kLevels; ++k)
    response[k] =
        255.0f * static_cast<float>(std::pow(static_cast<double>(k) / kLevels, frame.gamma));
  const auto noise_salt =
      static_cast<std::uint32_t>(hash_combine(r.options.seed, index, 0x6e6fULL));
  const float sigma = static_cast<float>(r.options.noise_sigma);
  const float gain = static_cast<float>(frame.gain);

  RenderedFrame out;
  out.image = cv::Mat(height, width, CV_8UC3);
  out.depth = cv::Mat(height, width, CV_32F);
  // Pixel-centre samples of three rows at a time: the row being finished and its neighbours.
  std::vector<Sample> rows(static_cast<std::size_t>(3) * width);
  const auto row = [&](int v) { return rows.data() + static_cast<std::size_t>(v % 3) * width; };
  const auto trace_row = [&](int v) {
    const std::uint8_t* body = r.body_mask.ptr<std::uint8_t>(v);
    for (int u = 0; u < width; ++u) {
      row(v)[u] = body[u] ? r.body[static_cast<std::size_t>(v) * width + u]
                          : r.sample(city, scene_from_camera, u, v);
    }
  };
  trace_row(0);
  for (int v = 0; v < height; ++v) {
    if (v + 1 < height) trace_row(v + 1);
    const Sample* above = v > 0 ? row(v - 1) : nullptr;
    const Sample* here = row(v);
    const Sample* below = v + 1 < height ? row(v + 1) : nullptr;
    auto* pixel = out.image.ptr<cv::Vec3b>(v);
    auto* depth = out.depth.ptr<float>(v);
    for (int u = 0; u < width; ++u) {
      // Where neighbouring pixels see different surfaces, average four sub-pixel rays instead
      // (depth stays that of the pixel centre, which the flow is computed for).
      const std::uint32_t id = here[u].surface;
      const bool edge = (u > 0 && here[u - 1].surface != id) ||
                        (u + 1 < width && here[u + 1].surface != id) ||
                        (above && above[u].surface != id) || (below && below[u].surface != id);
      cv::Vec3f color = here[u].color;
      if (edge) {
        color = cv::Vec3f(0, 0, 0);
        for (const auto& [du, dv] :
             {std::pair{-0.25, -0.25}, {0.25, -0.25}, {-0.25, 0.25}, {0.25, 0.25}})
          color += 0.25f * r.sample(city, scene_from_camera, u + du, v + dv).color;
      }
      depth[u] = here[u].depth;
      for (int c = 0; c < 3; ++c) {
        const float radiance = clamp01(gain * color[c]);
        // Four uniform bytes of one hash sum to a near-Gaussian with unit variance.
        const std::uint32_t h = lattice_hash(u, v, noise_salt + static_cast<std::uint32_t>(c));
        const float gauss =
            (static_cast<float>((h & 255) + ((h >> 8) & 255) + ((h >> 16) & 255) + (h >> 24)) -
             510.0f) /
            147.8f;
        const float value = response[static_cast<int>(radiance * kLevels + 0.5f)] + sigma * gauss;
        pixel[u][2 - c] = cv::saturate_cast<std::uint8_t>(value);
      }
    }
  }
  return out;
}

cv::Mat ground_truth_flow(const cv::Mat& depth_from, const cv::Mat& depth_to,
                          const cv::Mat& body_mask, const Camera& camera,
                          const Pose& next_from_prev) {
  CV_Assert(depth_from.type() == CV_32F && depth_to.type() == CV_32F &&
            depth_from.size() == depth_to.size() && body_mask.size() == depth_from.size() &&
            body_mask.type() == CV_8U);
  const int width = depth_from.cols, height = depth_from.rows;
  const Pose prev_from_next = next_from_prev.inverse();
  const auto ray = [&](double u, double v) {
    return Eigen::Vector3d((u - camera.cx) / camera.fx, (v - camera.cy) / camera.fy, 1.0);
  };
  const auto project = [&](const Eigen::Vector3d& p) {
    return Eigen::Vector2d(camera.fx * p.x() / p.z() + camera.cx,
                           camera.fy * p.y() / p.z() + camera.cy);
  };
  cv::Mat flow(height, width, CV_32FC2, cv::Scalar(kUnknownFlow, kUnknownFlow));
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      if (body_mask.at<std::uint8_t>(v, u)) {
        flow.at<cv::Vec2f>(v, u) = cv::Vec2f(0, 0);
        continue;
      }
      const float z = depth_from.at<float>(v, u);
      const bool sky = z == 0;
      // A point on the sky is at infinity: only the rotation moves it.
      const Eigen::Vector3d moved = sky ? Eigen::Vector3d(next_from_prev.R * ray(u, v))
                                        : Eigen::Vector3d(next_from_prev * (z * ray(u, v)));
      if (moved.z() <= 1e-6) continue;
      const Eigen::Vector2d q = project(moved);
      if (q.x() < 0 || q.y() < 0 || q.x() > width - 1 || q.y() > height - 1) continue;
      // Visible if one of the four pixels around q sees this point again: its own surface point
      // maps back to within a pixel of (u, v).
      bool visible = false;
      const int qu = static_cast<int>(q.x()), qv = static_cast<int>(q.y());
      for (int dv = 0; dv <= 1 && !visible; ++dv) {
        for (int du = 0; du <= 1 && !visible; ++du) {
          const int nu = std::min(qu + du, width - 1), nv = std::min(qv + dv, height - 1);
          if (body_mask.at<std::uint8_t>(nv, nu)) continue;
          const float zt = depth_to.at<float>(nv, nu);
          if (sky || zt == 0) {
            visible = sky && zt == 0;
            continue;
          }
          const Eigen::Vector3d back = prev_from_next * (zt * ray(nu, nv));
          visible = back.z() > 1e-6 && (project(back) - Eigen::Vector2d(u, v)).norm() <= 1.0;
        }
      }
      if (visible)
        flow.at<cv::Vec2f>(v, u) =
            cv::Vec2f(static_cast<float>(q.x() - u), static_cast<float>(q.y() - v));
    }
  }
  return flow;
}

}  // namespace matchloc::synth
