#include "eval/plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <set>
#include <stdexcept>

#include "core/error.h"
#include "io/image.h"

namespace matchloc::eval {
namespace {

// BGR
const cv::Scalar kBackground(255, 255, 255), kGrid(228, 228, 228), kInk(60, 60, 60);
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;

cv::Scalar colour_of(const PlotOptions::Bgr& bgr) { return cv::Scalar(bgr[0], bgr[1], bgr[2]); }

std::vector<cv::Point2d> project(const Trajectory& trajectory, PlotPlane plane,
                                 const std::string& path, const char* which) {
  std::vector<cv::Point2d> points;
  for (const Pose& pose : trajectory.poses) {
    if (!pose.t.allFinite())
      throw InputError(path, std::string("the ") + which + " has a non-finite position");
    points.emplace_back(pose.t.x(), plane == PlotPlane::xz ? pose.t.z() : pose.t.y());
  }
  return points;
}

// World (metres) to pixels with one scale for both axes, the data centred in `area`.
struct View {
  cv::Rect area;
  cv::Point2d centre;
  double pixels_per_metre = 1;

  cv::Point to_pixel(const cv::Point2d& p) const {
    return {static_cast<int>(
                std::lround(area.x + area.width / 2.0 + (p.x - centre.x) * pixels_per_metre)),
            static_cast<int>(
                std::lround(area.y + area.height / 2.0 - (p.y - centre.y) * pixels_per_metre))};
  }
  double half_width_m() const { return area.width / 2.0 / pixels_per_metre; }
  double half_height_m() const { return area.height / 2.0 / pixels_per_metre; }
};

View fit_view(const std::vector<cv::Point2d>& points, const cv::Rect& area) {
  cv::Point2d lo(std::numeric_limits<double>::max(), std::numeric_limits<double>::max());
  cv::Point2d hi = -lo;
  for (const cv::Point2d& p : points) {
    lo = {std::min(lo.x, p.x), std::min(lo.y, p.y)};
    hi = {std::max(hi.x, p.x), std::max(hi.y, p.y)};
  }
  // A 5 % margin, and at least a metre so that a standing camera still gets a scale.
  const double span_x = std::max(hi.x - lo.x, 1.0) * 1.1, span_y = std::max(hi.y - lo.y, 1.0) * 1.1;
  View view;
  view.area = area;
  view.centre = (lo + hi) * 0.5;
  view.pixels_per_metre = std::min(area.width / span_x, area.height / span_y);
  return view;
}

// 1, 2 or 5 times a power of ten, at least `rough`.
double nice_step(double rough) {
  const double power = std::pow(10.0, std::floor(std::log10(rough)));
  for (const double factor : {1.0, 2.0, 5.0}) {
    if (factor * power >= rough) return factor * power;
  }
  return 10 * power;
}

std::string tick_label(double value, double step) {
  const int decimals = std::max(0, -static_cast<int>(std::floor(std::log10(step) + 1e-9)));
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals,
                std::abs(value) < step * 1e-6 ? 0.0 : value);
  return buffer;
}

void put_text(cv::Mat& image, const std::string& text, cv::Point anchor, double scale,
              const cv::Scalar& colour, double align_x = 0, double align_y = 0, int thickness = 1) {
  int baseline = 0;
  const cv::Size size = cv::getTextSize(text, kFont, scale, thickness, &baseline);
  const cv::Point origin(anchor.x - static_cast<int>(align_x * size.width),
                         anchor.y + static_cast<int>(align_y * size.height));
  cv::putText(image, text, origin, kFont, scale, colour, thickness, cv::LINE_AA);
}

// Grid lines at least 70 pixels apart, further apart where the tick labels would touch.
double grid_step(const View& view, double font) {
  const double largest = std::max(std::abs(view.centre.x) + view.half_width_m(),
                                  std::abs(view.centre.y) + view.half_height_m());
  double step = nice_step(70 * font / view.pixels_per_metre);
  for (;;) {
    int baseline = 0;
    const int width =
        cv::getTextSize(tick_label(-largest, step), kFont, 0.45 * font, 1, &baseline).width;
    if (step * view.pixels_per_metre >= width + 20 * font) return step;
    step = nice_step(step * 1.01);  // the next nice value
  }
}

void draw_grid(cv::Mat& image, const View& view, double font, const std::string& u_axis,
               const std::string& v_axis) {
  const double step = grid_step(view, font);
  const int tick = std::max(4, static_cast<int>(5 * font));
  for (int axis = 0; axis < 2; ++axis) {
    const double centre = axis == 0 ? view.centre.x : view.centre.y;
    const double half = axis == 0 ? view.half_width_m() : view.half_height_m();
    const auto last = static_cast<long long>(std::floor((centre + half) / step));
    for (auto k = static_cast<long long>(std::ceil((centre - half) / step)); k <= last; ++k) {
      const double value = static_cast<double>(k) * step;
      if (axis == 0) {
        const int x = view.to_pixel({value, view.centre.y}).x;
        cv::line(image, {x, view.area.y}, {x, view.area.br().y}, kGrid, 1);
        cv::line(image, {x, view.area.br().y}, {x, view.area.br().y + tick}, kInk, 1);
        put_text(image, tick_label(value, step), {x, view.area.br().y + tick + 4}, 0.45 * font,
                 kInk, 0.5, 1.0);
      } else {
        const int y = view.to_pixel({view.centre.x, value}).y;
        cv::line(image, {view.area.x, y}, {view.area.br().x, y}, kGrid, 1);
        cv::line(image, {view.area.x - tick, y}, {view.area.x, y}, kInk, 1);
        put_text(image, tick_label(value, step), {view.area.x - tick - 4, y}, 0.45 * font, kInk,
                 1.0, 0.5);
      }
    }
  }
  cv::rectangle(image, view.area, kInk, 1);
  put_text(image, u_axis,
           {view.area.x + view.area.width / 2, image.rows - static_cast<int>(12 * font)},
           0.55 * font, kInk, 0.5, 0.0);
  put_text(image, v_axis, {view.area.x, view.area.y - static_cast<int>(8 * font)}, 0.55 * font,
           kInk, 0.5, 0.0);
}

void draw_dashed(cv::Mat& image, cv::Point a, cv::Point b, const cv::Scalar& colour, int thickness,
                 double dash) {
  const cv::Point2d delta = cv::Point2d(b - a);
  const double length = std::hypot(delta.x, delta.y);
  if (length < 1) return;
  for (double s = 0; s < length; s += 2 * dash) {
    const double e = std::min(s + dash * 1.2, length);
    cv::line(image, cv::Point2d(a) + delta * (s / length), cv::Point2d(a) + delta * (e / length),
             colour, thickness, cv::LINE_AA);
  }
}

// Solid, except the segments after the indices in `gaps`, dashed in gap_colour.
void draw_path(cv::Mat& image, const View& view, const std::vector<cv::Point2d>& points,
               const cv::Scalar& colour, int thickness, const std::set<std::size_t>& gaps,
               const cv::Scalar& gap_colour, double font) {
  for (std::size_t k = 0; k + 1 < points.size(); ++k) {
    const cv::Point a = view.to_pixel(points[k]), b = view.to_pixel(points[k + 1]);
    if (gaps.count(k)) {  // dashed, with dots at both ends so that short gaps show too
      draw_dashed(image, a, b, gap_colour, thickness, 7 * font);
      for (const cv::Point& end : {a, b}) {
        cv::circle(image, end, thickness + 2, gap_colour, cv::FILLED, cv::LINE_AA);
      }
    } else {
      cv::line(image, a, b, colour, thickness, cv::LINE_AA);
    }
  }
}

void draw_start_marker(cv::Mat& image, cv::Point at, const cv::Scalar& colour, double font) {
  const int radius = std::max(4, static_cast<int>(std::lround(6 * font)));
  cv::circle(image, at, radius, colour, cv::FILLED, cv::LINE_AA);
  cv::circle(image, at, radius, kInk, 1, cv::LINE_AA);
}

// A cross for the rotation heuristic, a dot outlined in ink for an assumed length.
void draw_mark(cv::Mat& image, cv::Point at, PlotMarkKind kind, const cv::Scalar& colour,
               double font) {
  const int thickness = std::max(2, static_cast<int>(std::lround(2 * font)));
  if (kind == PlotMarkKind::rotation_heuristic) {
    const int arm = std::max(4, static_cast<int>(std::lround(6 * font)));
    cv::line(image, at - cv::Point(arm, arm), at + cv::Point(arm, arm), colour, thickness,
             cv::LINE_AA);
    cv::line(image, at - cv::Point(arm, -arm), at + cv::Point(arm, -arm), colour, thickness,
             cv::LINE_AA);
  } else {
    const int radius = std::max(3, static_cast<int>(std::lround(5 * font)));
    cv::circle(image, at, radius, colour, cv::FILLED, cv::LINE_AA);
    cv::circle(image, at, radius, kInk, 1, cv::LINE_AA);
  }
}

struct LegendEntry {
  enum Style { line, dashed, marker, cross, dot };
  std::string label;
  cv::Scalar colour;
  Style style;
};

// In the corner of the plot area that covers the fewest points.
void draw_legend(cv::Mat& image, const View& view, const std::vector<LegendEntry>& entries,
                 const std::vector<cv::Point2d>& points, double font) {
  const int line_height = static_cast<int>(24 * font), swatch = static_cast<int>(30 * font);
  const int pad = static_cast<int>(10 * font);
  int text_width = 0;
  for (const LegendEntry& entry : entries) {
    int baseline = 0;
    text_width =
        std::max(text_width, cv::getTextSize(entry.label, kFont, 0.5 * font, 1, &baseline).width);
  }
  const cv::Size size(swatch + 3 * pad + text_width,
                      static_cast<int>(entries.size()) * line_height + pad);
  const cv::Rect inner(view.area.x + pad, view.area.y + pad, view.area.width - 2 * pad - size.width,
                       view.area.height - 2 * pad - size.height);
  cv::Rect best;
  std::size_t fewest = std::numeric_limits<std::size_t>::max();
  for (const cv::Point corner : {inner.tl(), cv::Point(inner.br().x, inner.y), inner.br(),
                                 cv::Point(inner.x, inner.br().y)}) {
    const cv::Rect box(corner, size);
    const auto covered = static_cast<std::size_t>(
        std::count_if(points.begin(), points.end(),
                      [&](const cv::Point2d& p) { return box.contains(view.to_pixel(p)); }));
    if (covered < fewest) {
      fewest = covered;
      best = box;
    }
  }
  cv::rectangle(image, best, kBackground, cv::FILLED);
  cv::rectangle(image, best, kInk, 1);
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const int y = best.y + pad / 2 + static_cast<int>(i) * line_height + line_height / 2;
    const cv::Point a(best.x + pad, y), b(best.x + pad + swatch, y);
    if (entries[i].style == LegendEntry::dashed) {
      draw_dashed(image, a, b, entries[i].colour, 2, 5 * font);
    } else if (entries[i].style == LegendEntry::marker) {
      draw_start_marker(image, (a + b) / 2, entries[i].colour, font);
    } else if (entries[i].style == LegendEntry::cross || entries[i].style == LegendEntry::dot) {
      draw_mark(image, (a + b) / 2,
                entries[i].style == LegendEntry::cross ? PlotMarkKind::rotation_heuristic
                                                       : PlotMarkKind::assumed_length,
                entries[i].colour, font);
    } else {
      cv::line(image, a, b, entries[i].colour, 2, cv::LINE_AA);
    }
    put_text(image, entries[i].label, {b.x + pad, y}, 0.5 * font, kInk, 0.0, 0.5);
  }
}

}  // namespace

PlotPlane parse_plot_plane(const std::string& name) {
  if (name == "xz") return PlotPlane::xz;
  if (name == "xy") return PlotPlane::xy;
  throw InputError("", "unknown plot plane '" + name + "' (known: xz, xy)");
}

void write_trajectory_plot(const std::string& png_path, const Trajectory& estimate,
                           const Trajectory* ground_truth,
                           const std::vector<std::size_t>& gap_after_index,
                           const PlotOptions& options) {
  if (estimate.empty()) throw InputError(png_path, "the estimate to plot has no poses");
  if (options.width < 200 || options.height < 200) {
    throw InputError(png_path, "a plot needs at least 200 x 200 pixels");
  }
  const std::set<std::size_t> gaps(gap_after_index.begin(), gap_after_index.end());
  if (!gaps.empty() && *gaps.rbegin() + 1 >= estimate.size()) {
    throw std::invalid_argument("write_trajectory_plot: a gap index lies past the estimate");
  }
  for (const PlotMark& mark : options.marks) {
    if (mark.index >= estimate.size())
      throw std::invalid_argument("write_trajectory_plot: a mark index lies past the estimate");
  }
  const std::vector<cv::Point2d> estimated = project(estimate, options.plane, png_path, "estimate");
  const std::vector<cv::Point2d> reference =
      ground_truth && !ground_truth->empty()
          ? project(*ground_truth, options.plane, png_path, "ground truth")
          : std::vector<cv::Point2d>{};
  std::vector<cv::Point2d> all = estimated;
  all.insert(all.end(), reference.begin(), reference.end());

  cv::Mat image(options.height, options.width, CV_8UC3, kBackground);
  const double font = std::min(options.width, options.height) / 800.0;
  const cv::Rect area(static_cast<int>(85 * font), static_cast<int>(60 * font),
                      options.width - static_cast<int>(110 * font),
                      options.height - static_cast<int>(120 * font));
  const View view = fit_view(all, area);
  const bool xz = options.plane == PlotPlane::xz;
  draw_grid(image, view, font, xz ? "x [m]" : "easting [m]", xz ? "z [m]" : "northing [m]");
  const int thickness = std::max(2, static_cast<int>(std::lround(2 * font)));
  const cv::Scalar estimate_colour = colour_of(options.estimate_colour),
                   ground_truth_colour = colour_of(options.ground_truth_colour),
                   gap_colour = colour_of(options.gap_colour);
  std::vector<LegendEntry> legend;
  if (!reference.empty()) {
    // Wider, so that it still shows where the estimate lies on top of it.
    draw_path(image, view, reference, ground_truth_colour, thickness + 2, {}, gap_colour, font);
    legend.push_back({"ground truth", ground_truth_colour, LegendEntry::line});
  }
  draw_path(image, view, estimated, estimate_colour, thickness, gaps, gap_colour, font);
  legend.push_back({"estimate", estimate_colour, LegendEntry::line});
  if (!gaps.empty()) legend.push_back({"gap in the estimate", gap_colour, LegendEntry::dashed});
  const cv::Scalar rotation_mark_colour = colour_of(options.rotation_mark_colour),
                   length_mark_colour = colour_of(options.length_mark_colour);
  bool rotations = false, lengths = false;
  for (const PlotMark& mark : options.marks) {
    const bool rotation = mark.kind == PlotMarkKind::rotation_heuristic;
    draw_mark(image, view.to_pixel(estimated[mark.index]), mark.kind,
              rotation ? rotation_mark_colour : length_mark_colour, font);
    (rotation ? rotations : lengths) = true;
  }
  if (rotations)
    legend.push_back(
        {"nothing measured: rotation by a rule", rotation_mark_colour, LegendEntry::cross});
  if (lengths) legend.push_back({"assumed length", length_mark_colour, LegendEntry::dot});
  // Start markers last, so that no line hides them.
  if (!reference.empty())
    draw_start_marker(image, view.to_pixel(reference.front()), ground_truth_colour, font);
  draw_start_marker(image, view.to_pixel(estimated.front()), estimate_colour, font);
  legend.push_back({"start", cv::Scalar(170, 170, 170), LegendEntry::marker});
  draw_legend(image, view, legend, all, font);
  put_text(image, options.title, {options.width / 2, static_cast<int>(28 * font)}, 0.75 * font,
           kInk, 0.5, 0.5, std::max(1, static_cast<int>(std::lround(2 * font))));

  io::write_image(png_path, image);
}

}  // namespace matchloc::eval
