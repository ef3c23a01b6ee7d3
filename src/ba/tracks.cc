#include "ba/tracks.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "pose/triangulation.h"

namespace matchloc {

std::vector<Track> build_tracks(const std::vector<PairInliers>& pairs, const Camera& camera) {
  std::vector<Track> tracks;
  std::unordered_map<int, std::size_t> in_frame;  // feature of frame k -> its track
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    std::unordered_map<int, std::size_t> in_next;
    if (!pairs[k].matches || !pairs[k].inliers) {
      in_frame.clear();
      continue;
    }
    const std::vector<Match>& matches = *pairs[k].matches;
    std::vector<cv::Point2f> a, b;
    for (const int i : *pairs[k].inliers) {
      a.push_back(matches.at(static_cast<std::size_t>(i)).a);
      b.push_back(matches[static_cast<std::size_t>(i)].b);
    }
    const std::vector<cv::Point2f> na = undistorted(a, camera), nb = undistorted(b, camera);
    for (std::size_t j = 0; j < na.size(); ++j) {
      const Match& m = matches[static_cast<std::size_t>((*pairs[k].inliers)[j])];
      if (m.index_b != Match::kNoFeature && in_next.count(m.index_b)) continue;
      const auto found = m.index_a == Match::kNoFeature ? in_frame.end() : in_frame.find(m.index_a);
      std::size_t id = tracks.size();
      if (found != in_frame.end()) {
        id = found->second;
        if (tracks[id].observations.back().frame == k + 1) continue;  // a matched twice
      } else {
        tracks.push_back({});
        tracks.back().observations.push_back({k, {na[j].x, na[j].y}});
      }
      tracks[id].observations.push_back({k + 1, {nb[j].x, nb[j].y}});
      if (m.index_b != Match::kNoFeature) in_next[m.index_b] = id;
    }
    in_frame = std::move(in_next);
  }
  return tracks;
}

void triangulate_tracks(std::vector<Track>& tracks, const std::vector<Pose>& camera_from_world,
                        double focal_px, const TriangulationOptions& options) {
  options.validate();
  const double cos_parallax = std::cos(options.min_parallax_deg * kPi / 180);
  for (Track& track : tracks) {
    track.triangulated = false;
    const std::size_t n = track.observations.size();
    Eigen::MatrixXd A(2 * n, 4);
    for (std::size_t i = 0; i < n; ++i) {
      const TrackObservation& obs = track.observations[i];
      const Pose& pose = camera_from_world.at(obs.frame);
      Eigen::Matrix<double, 3, 4> P;
      P << pose.R, pose.t;
      A.row(static_cast<Eigen::Index>(2 * i)) = obs.normalised.x() * P.row(2) - P.row(0);
      A.row(static_cast<Eigen::Index>(2 * i + 1)) = obs.normalised.y() * P.row(2) - P.row(1);
    }
    const Eigen::Vector4d X =
        Eigen::JacobiSVD<Eigen::MatrixXd>(A, Eigen::ComputeFullV).matrixV().col(3);
    if (!(std::abs(X.w()) > 1e-12)) continue;
    track.point = X.head<3>() / X.w();
    bool ok = track.point.allFinite();
    double worst = 0, widest = 1;
    std::vector<Eigen::Vector3d> rays;  // the observed directions, in the world frame
    for (std::size_t i = 0; ok && i < n; ++i) {
      const TrackObservation& obs = track.observations[i];
      const Pose& pose = camera_from_world[obs.frame];
      const Eigen::Vector3d p = pose * track.point;
      ok = p.z() > 0;
      worst = std::max(worst, focal_px * (p.hnormalized() - obs.normalised).norm());
      // The parallax of the observations, not of the point: frames that share a centre see
      // none, and their linear solution is that centre.
      rays.push_back((pose.R.transpose() * obs.normalised.homogeneous()).normalized());
      for (std::size_t j = 0; j < i; ++j) widest = std::min(widest, rays[i].dot(rays[j]));
    }
    track.max_reprojection_px = worst;
    track.parallax_deg = std::acos(std::clamp(widest, -1.0, 1.0)) * 180 / kPi;
    track.triangulated = ok && worst <= options.max_reprojection_px && widest <= cos_parallax;
  }
}

}  // namespace matchloc
