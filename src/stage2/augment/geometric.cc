#include "stage2/augment/geometric.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "stage2/augment/option_checks.h"

namespace matchloc::stage2 {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr double kPi = 3.14159265358979323846;

// Augmentations replace the sample's Mats instead of writing into them, so that a copy of the
// struct made before (which shares the pixel buffers) keeps its values.
cv::Mat flipped(const cv::Mat& mat) {
  cv::Mat out;
  cv::flip(mat, out, 1);
  return out;
}

cv::Mat cropped(const cv::Mat& mat, const cv::Rect& crop) { return mat(crop).clone(); }

// Mirror derivation. With S = diag(-1, 1, 1), a point X = (x, y, z) of a camera's frame is seen
// at u = fx x / z + cx, and u' = (W - 1) - u = fx (-x) / z + ((W - 1) - cx): the mirrored image
// is what a camera with principal point (W - 1) - cx sees of the mirrored point S X (the same
// for v, which S keeps). Mirroring the whole scene in each camera's own frame, X_a' = S X_a and
// X_b' = S X_b = S (R X_a + t) = (S R S) X_a' + S t since S^-1 = S: the mirrored pair moves by
// R' = S R S (det R' = det R = 1, still a rotation: yaw and roll change sign, pitch stays) and
// t' = S t. Radial distortion is symmetric in x; the tangential terms need p2 -> -p2 so that the
// x offset flips sign with x (p1 multiplies x y in dx and r^2 + 2 y^2 in dy, both consistent).
Pose mirrored(const Pose& pose) {
  const Eigen::Matrix3d S = Eigen::Vector3d(-1, 1, 1).asDiagonal();
  Pose out;
  out.R = S * pose.R * S;  // negations only: exact, and an involution
  out.t = S * pose.t;
  return out;
}

// Pixel (u, v) moves to (u + fx, v + fy); mirrored, (W-1-u, v) moves to (W-1-u-fx, v+fy).
cv::Mat mirrored_flow(const cv::Mat& flow) {
  cv::Mat out = flipped(flow);
  out.forEach<cv::Vec2f>([](cv::Vec2f& f, const int*) { f[0] = -f[0]; });
  return out;
}

cv::Mat to_cv(const Eigen::Matrix3d& m) {
  cv::Mat out(3, 3, CV_64F);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out.at<double>(r, c) = m(r, c);
  return out;
}

Eigen::Vector2d apply(const Eigen::Matrix3d& H, double u, double v, double& w) {
  const Eigen::Vector3d h = H * Eigen::Vector3d(u, v, 1);
  w = h.z();
  return h.head<2>() / h.z();
}

bool inside(const Eigen::Vector2d& p, const cv::Size& size) {
  return p.x() >= 0 && p.y() >= 0 && p.x() <= size.width - 1 && p.y() <= size.height - 1;
}

// Depth of b at a sub-pixel position: bilinear where the four neighbours are known and within
// 5 % of each other (one surface), else the nearest pixel's, so that depth edges do not make
// points between a facade and the street behind it.
float sample_depth(const cv::Mat& depth, const Eigen::Vector2d& p) {
  const int u0 = std::min(static_cast<int>(p.x()), depth.cols - 2);
  const int v0 = std::min(static_cast<int>(p.y()), depth.rows - 2);
  const float du = static_cast<float>(p.x() - u0), dv = static_cast<float>(p.y() - v0);
  const float d00 = depth.at<float>(v0, u0), d01 = depth.at<float>(v0, u0 + 1);
  const float d10 = depth.at<float>(v0 + 1, u0), d11 = depth.at<float>(v0 + 1, u0 + 1);
  const float lo = std::min({d00, d01, d10, d11}), hi = std::max({d00, d01, d10, d11});
  if (lo > 0 && hi <= 1.05f * lo)
    return (d00 * (1 - du) + d01 * du) * (1 - dv) + (d10 * (1 - du) + d11 * du) * dv;
  return depth.at<float>(cvRound(p.y()), cvRound(p.x()));
}

// Rotation derivation. Camera b turns about its centre: x_b' = dR x_b, so b'_from_a is
// (dR R, dR t). A point seen in b at pixel p (x_b = z K^-1 (p, 1), the ray's third component
// being 1) is seen in b' at K dR x_b ~ K dR K^-1 p = H p whatever its depth, and at depth
// z' = (dR x_b).z = z * row3(dR) K^-1 (p, 1).
cv::Mat rotated_depth(const cv::Mat& depth, const Eigen::Matrix3d& K, const Eigen::Matrix3d& dR,
                      const Eigen::Matrix3d& H, const cv::Rect& crop) {
  const Eigen::Matrix3d H_inverse = H.inverse();
  const Eigen::RowVector3d depth_row = dR.row(2) * K.inverse();
  cv::Mat out(crop.size(), CV_32F, cv::Scalar(0));
  for (int v = 0; v < crop.height; ++v) {
    for (int u = 0; u < crop.width; ++u) {
      double w = 0;
      const Eigen::Vector2d p = apply(H_inverse, u + crop.x, v + crop.y, w);
      const float z = sample_depth(depth, p);
      if (z > 0)
        out.at<float>(v, u) =
            static_cast<float>(z * depth_row.dot(Eigen::Vector3d(p.x(), p.y(), 1)));
    }
  }
  return out;
}

// The flow's ends move by H; both ends' pixels shift by the crop's corner, which cancels in the
// difference except for the bounds check.
cv::Mat rotated_flow(const cv::Mat& flow, const Eigen::Matrix3d& H, const cv::Rect& crop) {
  cv::Mat out(crop.size(), CV_32FC2, cv::Scalar(kNaN, kNaN));
  for (int v = 0; v < crop.height; ++v) {
    for (int u = 0; u < crop.width; ++u) {
      const int old_u = u + crop.x, old_v = v + crop.y;
      const cv::Vec2f f = flow.at<cv::Vec2f>(old_v, old_u);
      if (!flow_known(f)) continue;
      double w = 0;
      const Eigen::Vector2d end = apply(H, old_u + f[0], old_v + f[1], w);
      const Eigen::Vector2d end_in_crop = end - Eigen::Vector2d(crop.x, crop.y);
      if (w <= 0 || !inside(end_in_crop, crop.size())) continue;
      out.at<cv::Vec2f>(v, u) =
          cv::Vec2f(static_cast<float>(end.x() - old_u), static_cast<float>(end.y() - old_v));
    }
  }
  return out;
}

Pose rotated(const Pose& pose, const Eigen::Matrix3d& extra) {
  Pose out;
  out.R = extra * pose.R;
  out.t = extra * pose.t;
  return out;
}

}  // namespace

void mirror(PairSample& sample) {
  validate(sample, "mirror");
  sample.image_a = flipped(sample.image_a);
  sample.image_b = flipped(sample.image_b);
  sample.depth_a = flipped(sample.depth_a);
  sample.depth_b = flipped(sample.depth_b);
  sample.flow = mirrored_flow(sample.flow);
  sample.camera.cx = (sample.camera.width - 1) - sample.camera.cx;
  sample.camera.dist[3] = -sample.camera.dist[3];  // p2
  sample.target = mirrored(sample.target);
  sample.stage1 = mirrored(sample.stage1);
}

void RotationOptions::validate() const {
  checks::range(max_degrees, max_degrees, 0, 20, "rotation.max_degrees");
}

Eigen::Matrix3d random_small_rotation(const RotationOptions& options, std::mt19937& rng) {
  options.validate();
  std::normal_distribution<double> normal;
  Eigen::Vector3d axis;
  do {
    axis = Eigen::Vector3d(normal(rng), normal(rng), normal(rng));
  } while (axis.norm() < 1e-9);
  const double degrees = std::uniform_real_distribution<double>(0, options.max_degrees)(rng);
  return rotation_about(axis.normalized(), degrees * kPi / 180);
}

cv::Rect centred_valid_crop(const Eigen::Matrix3d& homography, const cv::Size& size) {
  const Eigen::Matrix3d H_inverse = homography.inverse();
  const double half_w = 0.5 * (size.width - 1), half_h = 0.5 * (size.height - 1);
  // H^-1 keeps lines straight where no point crosses infinity (small rotations), so the crop is
  // valid when its four corners come from inside the image.
  const auto valid = [&](double scale) {
    for (double sx : {-1.0, 1.0}) {
      for (double sy : {-1.0, 1.0}) {
        double w = 0;
        const Eigen::Vector2d p =
            apply(H_inverse, half_w + sx * scale * half_w, half_h + sy * scale * half_h, w);
        if (w <= 0 || !inside(p, size)) return false;
      }
    }
    return true;
  };
  double lo = 0, hi = 1;
  if (valid(1)) {
    lo = 1;
  } else {
    for (int i = 0; i < 50; ++i) (valid(0.5 * (lo + hi)) ? lo : hi) = 0.5 * (lo + hi);
  }
  const int margin_x = static_cast<int>(std::ceil((1 - lo) * half_w - 1e-9));
  const int margin_y = static_cast<int>(std::ceil((1 - lo) * half_h - 1e-9));
  const cv::Rect crop(margin_x, margin_y, size.width - 2 * margin_x, size.height - 2 * margin_y);
  if (lo < 0.1 || crop.width < 2 || crop.height < 2)
    throw InputError(checks::kWhere, "the extra rotation leaves too little of the image");
  return crop;
}

void rotate_second_camera(PairSample& sample, const Eigen::Matrix3d& extra) {
  validate(sample, "rotate_second_camera");
  if (sample.camera.has_distortion())
    throw InputError("rotate_second_camera", "the camera must be undistorted");
  const cv::Size size(sample.camera.width, sample.camera.height);
  const Eigen::Matrix3d K = sample.camera.K();
  const Eigen::Matrix3d H = K * extra * K.inverse();
  const cv::Rect crop = centred_valid_crop(H, size);

  Eigen::Matrix3d to_crop = Eigen::Matrix3d::Identity();
  to_crop(0, 2) = -crop.x;
  to_crop(1, 2) = -crop.y;
  cv::Mat image_b;
  cv::warpPerspective(sample.image_b, image_b, to_cv(to_crop * H), crop.size(), cv::INTER_LINEAR,
                      cv::BORDER_REPLICATE);
  sample.depth_b = rotated_depth(sample.depth_b, K, extra, H, crop);
  sample.image_b = image_b;
  sample.flow = rotated_flow(sample.flow, H, crop);
  sample.image_a = cropped(sample.image_a, crop);
  sample.depth_a = cropped(sample.depth_a, crop);
  sample.camera.cx -= crop.x;
  sample.camera.cy -= crop.y;
  sample.camera.width = crop.width;
  sample.camera.height = crop.height;
  // The stage-1 estimate is amended like the target: an ideal stage 1 run on the rotated images
  // would find the rotated motion, and the refiner's correction in a's frame,
  // stage1^-1 * target (R1^T dR^T dR R = R1^T R), stays what it was.
  sample.target = rotated(sample.target, extra);
  sample.stage1 = rotated(sample.stage1, extra);
}

Eigen::Matrix3d rotate_second_camera(PairSample& sample, const RotationOptions& options,
                                     std::mt19937& rng) {
  const Eigen::Matrix3d extra = random_small_rotation(options, rng);
  rotate_second_camera(sample, extra);
  return extra;
}

}  // namespace matchloc::stage2
