// The geometric augmentations on a rendered street pair with exact depth and flow: after each
// one, every pixel of a with known depth, back-projected with the amended camera and depth_a and
// moved by the amended target pose, lands where the amended flow says, at the amended depth_b.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <random>
#include <vector>

#include "core/error.h"
#include "stage2/augment/augment.h"
#include "synth/synth.h"

namespace matchloc::stage2 {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegree = kPi / 180;

// Frame i -> i + 1 of a clean synthetic drive (no hood, noise or exposure changes): the one
// turning most (below 0.2 rad) while moving 2-15 m, so that both rotation and parallax show.
PairSample render_pair() {
  synth::SynthOptions options;
  options.width = 320;
  options.height = 240;
  options.frames = 150;  // reaches the first turn; only two frames are rendered
  options.vehicle_body = false;
  options.exposure_changes = false;
  options.noise_sigma = 0;
  const synth::SynthSequence sequence = synth::generate_sequence(options);
  const auto motion = [&](std::size_t i) {
    return sequence.frames[i + 1].world_from_camera.inverse() *
           sequence.frames[i].world_from_camera;
  };
  std::size_t best = 0;
  double best_angle = -1;
  for (std::size_t i = 0; i + 1 < sequence.frames.size(); ++i) {
    const Pose m = motion(i);
    const double angle = rotation_angle(m.R);
    if (m.t.norm() > 2 && m.t.norm() < 15 && angle < 0.2 && angle > best_angle) {
      best = i;
      best_angle = angle;
    }
  }
  const synth::Renderer renderer(options);
  const synth::RenderedFrame a = renderer.render(sequence, best);
  const synth::RenderedFrame b = renderer.render(sequence, best + 1);
  PairSample sample;
  sample.image_a = a.image;
  sample.image_b = b.image;
  sample.depth_a = a.depth;
  sample.depth_b = b.depth;
  sample.camera = sequence.camera;
  sample.dt = sequence.frames[best + 1].timestamp - sequence.frames[best].timestamp;
  sample.target = motion(best);
  sample.flow = synth::ground_truth_flow(a.depth, b.depth, renderer.body_mask(), sequence.camera,
                                         sample.target);
  sample.flow.forEach<cv::Vec2f>([](cv::Vec2f& f, const int*) {
    if (!synth::flow_known(f)) f = cv::Vec2f::all(std::numeric_limits<float>::quiet_NaN());
  });
  // Off centre, as calibrated principal points are, so that the mirror's cx -> (W - 1) - cx
  // shows in the reprojection: cut 24 columns and 8 rows off the left and top of everything
  // (flow is a difference of pixels, so it stays). The views into the renders are not
  // continuous in memory, which the augmentations have to handle too.
  const cv::Rect off_centre(24, 8, options.width - 24, options.height - 8);
  for (cv::Mat* m :
       {&sample.image_a, &sample.image_b, &sample.depth_a, &sample.depth_b, &sample.flow})
    *m = (*m)(off_centre);
  sample.camera.cx -= off_centre.x;
  sample.camera.cy -= off_centre.y;
  sample.camera.width = off_centre.width;
  sample.camera.height = off_centre.height;
  // A stage-1 estimate 1 degree and a little translation off the truth.
  sample.stage1.R =
      rotation_about(Eigen::Vector3d(0.2, 1, 0.1).normalized(), kDegree) * sample.target.R;
  sample.stage1.t = sample.target.t + Eigen::Vector3d(0.05, -0.02, 0.1);
  return sample;
}

const PairSample& rendered_pair() {
  static const PairSample sample = render_pair();
  return sample;
}

double percentile(std::vector<double> values, double fraction) {
  if (values.empty()) return std::numeric_limits<double>::infinity();
  const auto k = static_cast<std::ptrdiff_t>(fraction * static_cast<double>(values.size() - 1));
  std::nth_element(values.begin(), values.begin() + k, values.end());
  return values[static_cast<std::size_t>(k)];
}

// Depth of b at a sub-pixel position where its four neighbours see one surface (within 2 %);
// 0 elsewhere (edges, sky, outside), where a comparison would measure interpolation, not pose.
double depth_on_one_surface(const cv::Mat& depth, const Eigen::Vector2d& q) {
  const int u = static_cast<int>(std::floor(q.x())), v = static_cast<int>(std::floor(q.y()));
  if (u < 0 || v < 0 || u + 1 >= depth.cols || v + 1 >= depth.rows) return 0;
  const double du = q.x() - u, dv = q.y() - v;
  const double d00 = depth.at<float>(v, u), d01 = depth.at<float>(v, u + 1);
  const double d10 = depth.at<float>(v + 1, u), d11 = depth.at<float>(v + 1, u + 1);
  const double lo = std::min({d00, d01, d10, d11}), hi = std::max({d00, d01, d10, d11});
  if (lo <= 0 || hi > 1.02 * lo) return 0;
  return (d00 * (1 - du) + d01 * du) * (1 - dv) + (d10 * (1 - du) + d11 * du) * dv;
}

struct Consistency {
  std::vector<double> flow_px;    // |project(target * backproject(p, depth_a)) - (p + flow)|
  std::vector<double> sky_px;     // the same on the sky, moved by the rotation alone
  std::vector<double> depth_rel;  // |depth_b there - z of the moved point| / z
};

Consistency consistency(const PairSample& s) {
  const Eigen::Matrix3d K = s.camera.K(), K_inverse = K.inverse();
  const auto project = [&](const Eigen::Vector3d& x) {
    return Eigen::Vector2d((K * x).head<2>() / x.z());
  };
  Consistency c;
  for (int v = 0; v < s.flow.rows; ++v) {
    for (int u = 0; u < s.flow.cols; ++u) {
      const cv::Vec2f f = s.flow.at<cv::Vec2f>(v, u);
      if (!flow_known(f)) continue;
      const Eigen::Vector2d end(u + f[0], v + f[1]);
      const Eigen::Vector3d ray = K_inverse * Eigen::Vector3d(u, v, 1);
      const double z = s.depth_a.at<float>(v, u);
      if (z == 0) {
        c.sky_px.push_back((project(s.target.R * ray) - end).norm());
        continue;
      }
      const Eigen::Vector3d moved = s.target * (z * ray);
      c.flow_px.push_back((project(moved) - end).norm());
      const double z_b = depth_on_one_surface(s.depth_b, project(moved));
      if (z_b > 0) c.depth_rel.push_back(std::abs(z_b - moved.z()) / moved.z());
    }
  }
  return c;
}

// Tolerances: the rendered flow and depth are exact up to float rounding, so the pose check
// allows 0.05 px median / 0.5 px at the 95th percentile; depth_b is resampled through a warp, so
// 0.5 % median and 3 % at the 95th percentile.
void expect_consistent(const PairSample& s, const char* what) {
  const Consistency c = consistency(s);
  SCOPED_TRACE(what);
  ASSERT_GT(c.flow_px.size(), 5000u);
  ASSERT_GT(c.depth_rel.size(), 3000u);
  const double flow_median = percentile(c.flow_px, 0.5), flow_p95 = percentile(c.flow_px, 0.95);
  const double sky_median = percentile(c.sky_px, 0.5);
  const double depth_median = percentile(c.depth_rel, 0.5);
  const double depth_p95 = percentile(c.depth_rel, 0.95);
  std::printf(
      "%s: %zu points, flow error median %.2g px p95 %.2g px, sky %zu median %.2g px, "
      "depth_b %zu relative error median %.2g p95 %.2g\n",
      what, c.flow_px.size(), flow_median, flow_p95, c.sky_px.size(), sky_median,
      c.depth_rel.size(), depth_median, depth_p95);
  EXPECT_LT(flow_median, 0.05);
  EXPECT_LT(flow_p95, 0.5);
  if (!c.sky_px.empty()) {
    EXPECT_LT(sky_median, 0.05);
  }
  EXPECT_LT(depth_median, 0.005);
  EXPECT_LT(depth_p95, 0.03);
}

double rotation_error(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return rotation_angle(a.transpose() * b);
}

// Essential matrix and recoverPose on the flow's correspondences (every 3rd pixel).
Pose recovered_pose(const PairSample& s) {
  std::vector<cv::Point2f> points_a, points_b;
  for (int v = 0; v < s.flow.rows; v += 3) {
    for (int u = 0; u < s.flow.cols; u += 3) {
      const cv::Vec2f f = s.flow.at<cv::Vec2f>(v, u);
      if (!flow_known(f)) continue;
      points_a.emplace_back(static_cast<float>(u), static_cast<float>(v));
      points_b.emplace_back(u + f[0], v + f[1]);
    }
  }
  const Eigen::Matrix3d K = s.camera.K();
  const cv::Matx33d K_cv(K(0, 0), K(0, 1), K(0, 2), K(1, 0), K(1, 1), K(1, 2), 0, 0, 1);
  cv::Mat inliers;
  const cv::Mat E = cv::findEssentialMat(points_a, points_b, K_cv, cv::RANSAC, 0.999, 0.3, inliers);
  cv::Mat R, t;
  cv::recoverPose(E, points_a, points_b, K_cv, R, t, inliers);
  Pose pose;
  for (int r = 0; r < 3; ++r) {
    pose.t(r) = t.at<double>(r);
    for (int c = 0; c < 3; ++c) pose.R(r, c) = R.at<double>(r, c);
  }
  return pose;
}

void expect_recovered_pose_is_the_target(const PairSample& s, const char* what) {
  const Pose recovered = recovered_pose(s);
  const double rotation = rotation_error(recovered.R, s.target.R) / kDegree;
  const double direction =
      std::acos(std::clamp(recovered.t.normalized().dot(s.target.t.normalized()), -1.0, 1.0)) /
      kDegree;
  std::printf("%s: recoverPose rotation error %.3g deg, translation direction %.3g deg\n", what,
              rotation, direction);
  EXPECT_LT(rotation, 0.2) << what;
  EXPECT_LT(direction, 1.0) << what;
}

// The refiner's correction in a's frame, stage1^-1 * target.
Pose correction(const PairSample& s) { return s.stage1.inverse() * s.target; }

TEST(AugmentGeometry, RenderedPairIsConsistentBeforeAugmenting) {
  const PairSample& s = rendered_pair();
  std::printf("pair: dt %.2f s, rotation %.2f deg, translation %.2f m\n", s.dt,
              rotation_angle(s.target.R) / kDegree, s.target.t.norm());
  expect_consistent(s, "unchanged");
  expect_recovered_pose_is_the_target(s, "unchanged");
}

TEST(Mirror, TargetStaysConsistentWithFlowAndDepth) {
  PairSample s = rendered_pair();
  mirror(s);
  expect_consistent(s, "mirror");
  expect_recovered_pose_is_the_target(s, "mirror");
  // The reflection turns the other way: yaw changes sign.
  const Eigen::Matrix3d& before = rendered_pair().target.R;
  EXPECT_NEAR(s.target.R(0, 2), -before(0, 2), 1e-15);
  EXPECT_GT(std::abs(before(0, 2)), 0.01);
  EXPECT_NEAR(rotation_angle(correction(s).R), rotation_angle(correction(rendered_pair()).R),
              1e-12);
}

TEST(RotateSecondCamera, TargetStaysConsistentWithFlowAndDepth) {
  const Eigen::Matrix3d extra =
      rotation_about(Eigen::Vector3d(0.3, 1, 0.5).normalized(), 3 * kDegree);
  PairSample s = rendered_pair();
  rotate_second_camera(s, extra);
  expect_consistent(s, "rotation 3 deg");
  expect_recovered_pose_is_the_target(s, "rotation 3 deg");
  EXPECT_LT(rotation_error(s.target.R, extra * rendered_pair().target.R), 1e-12);
  // The stage-1 estimate is amended alike, so the correction to learn stays the same.
  const Pose before = correction(rendered_pair()), after = correction(s);
  EXPECT_LT(rotation_error(before.R, after.R), 1e-12);
  EXPECT_LT((before.t - after.t).norm(), 1e-12);
}

TEST(RotateSecondCamera, CropIsCommonCentredAndShiftsThePrincipalPoint) {
  const PairSample& original = rendered_pair();
  PairSample s = original;
  rotate_second_camera(s, rotation_about(Eigen::Vector3d(1, 0.2, 0.4).normalized(), 4 * kDegree));
  const int margin_x = (original.camera.width - s.camera.width) / 2;
  const int margin_y = (original.camera.height - s.camera.height) / 2;
  EXPECT_GT(margin_x, 0);
  EXPECT_GT(margin_y, 0);
  EXPECT_EQ(original.camera.width - s.camera.width, 2 * margin_x);
  EXPECT_EQ(original.camera.height - s.camera.height, 2 * margin_y);
  EXPECT_EQ(s.camera.cx, original.camera.cx - margin_x);
  EXPECT_EQ(s.camera.cy, original.camera.cy - margin_y);
  for (const cv::Mat* m : {&s.image_a, &s.image_b, &s.depth_a, &s.depth_b, &s.flow})
    EXPECT_EQ(m->size(), cv::Size(s.camera.width, s.camera.height));
  // image_a and depth_a are the centre of the originals, untouched.
  const cv::Rect crop(margin_x, margin_y, s.camera.width, s.camera.height);
  EXPECT_EQ(cv::norm(s.image_a, original.image_a(crop), cv::NORM_INF), 0);
  EXPECT_EQ(cv::norm(s.depth_a, original.depth_a(crop), cv::NORM_INF), 0);
  EXPECT_NO_THROW(validate(s, "rotated"));
}

TEST(CentredValidCrop, KeepsOnlyWarpedPixelsAndIsTheLargest) {
  const Eigen::Matrix3d K = rendered_pair().camera.K();
  const cv::Size size(rendered_pair().camera.width, rendered_pair().camera.height);
  std::mt19937 rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Matrix3d H = K * random_small_rotation(RotationOptions{5}, rng) * K.inverse();
    const cv::Rect crop = centred_valid_crop(H, size);
    const Eigen::Matrix3d H_inverse = H.inverse();
    const auto source_inside = [&](int u, int v) {
      const Eigen::Vector3d p = H_inverse * Eigen::Vector3d(u, v, 1);
      const double x = p.x() / p.z(), y = p.y() / p.z();
      return x >= 0 && y >= 0 && x <= size.width - 1 && y <= size.height - 1;
    };
    EXPECT_EQ(2 * crop.x + crop.width, size.width);  // centred
    EXPECT_EQ(2 * crop.y + crop.height, size.height);
    bool all_inside = true, grown_inside = true;
    for (int v = crop.y; v < crop.y + crop.height; ++v)
      for (int u = crop.x; u < crop.x + crop.width; ++u) all_inside &= source_inside(u, v);
    // One more pixel of margin on every side would reach outside (the crop is the largest of
    // its aspect ratio to within a pixel).
    for (int u : {crop.x - 2, crop.x + crop.width + 1})
      for (int v : {crop.y - 2, crop.y + crop.height + 1}) grown_inside &= source_inside(u, v);
    EXPECT_TRUE(all_inside) << "trial " << trial;
    EXPECT_FALSE(grown_inside) << "trial " << trial;
  }
}

TEST(RotateSecondCamera, RejectsADistortedCamera) {
  PairSample s = rendered_pair();
  s.camera.dist[0] = 0.1;
  EXPECT_THROW(rotate_second_camera(s, Eigen::Matrix3d::Identity()), InputError);
}

TEST(Augment, RandomDrawsKeepTheTargetConsistent) {
  AugmentOptions options;
  options.mirror_probability = 0.5;
  options.rotation_probability = 1;
  options.rotation.max_degrees = 5;
  for (unsigned seed = 1; seed <= 4; ++seed) {
    PairSample s = rendered_pair();
    std::mt19937 rng(seed);
    augment(s, options, rng);
    const std::string what = "augment seed " + std::to_string(seed);
    expect_consistent(s, what.c_str());
    expect_recovered_pose_is_the_target(s, what.c_str());
  }
}

}  // namespace
}  // namespace matchloc::stage2
