#include "pair_sets.h"

#include <Eigen/Dense>
#include <filesystem>
#include <map>
#include <opencv2/core.hpp>
#include <stdexcept>
#include <utility>

#include "core/error.h"
#include "io/image.h"
#include "io/text.h"

namespace matchloc::bench {
namespace {

bool same_intrinsics(const Camera& a, const Camera& b) {
  return a.fx == b.fx && a.fy == b.fy && a.cx == b.cx && a.cy == b.cy && a.dist == b.dist;
}

// Row-major numbers of one line, from field `begin` on.
Eigen::MatrixXd read_matrix(const std::vector<std::string_view>& fields, std::size_t begin,
                            int rows, int cols, const std::string& where, const std::string& what) {
  Eigen::MatrixXd m(rows, cols);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c)
      m(r, c) = io::parse_number(fields[begin + r * cols + c], where, what + ": ");
  return m;
}

Camera pinhole(const Eigen::Matrix3d& K, const std::string& where, const std::string& what) {
  if (K(0, 1) != 0 || K(1, 0) != 0 || K(2, 0) != 0 || K(2, 1) != 0 || K(2, 2) != 1)
    throw InputError(where, what + " is not a pinhole matrix [fx 0 cx; 0 fy cy; 0 0 1]");
  Camera camera;
  camera.fx = K(0, 0);
  camera.fy = K(1, 1);
  camera.cx = K(0, 2);
  camera.cy = K(1, 2);
  camera.validate(where);
  return camera;
}

Pose rigid(const Eigen::Matrix4d& T, const std::string& where) {
  const Pose pose = Pose::from_matrix(T);
  if ((T.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).norm() > 1e-6 ||
      !(pose.R.transpose() * pose.R).isApprox(Eigen::Matrix3d::Identity(), 1e-3) ||
      pose.R.determinant() < 0)
    throw InputError(where, "T_0to1 is not a rigid transform (rotation and translation)");
  return pose;
}

int quarter_turns(std::string_view field, const std::string& where) {
  const double value = io::parse_number(field, where, "rotation: ");
  if (value != 0 && value != 1 && value != 2 && value != 3)
    throw InputError(where, "rotation must be 0, 1, 2 or 3 quarter turns");
  return static_cast<int>(value);
}

}  // namespace

double PairSet::mean_step_m() const {
  if (pairs.empty()) return 0;
  double sum = 0;
  for (const PosePair& pair : pairs) sum += pair.second_from_first.t.norm();
  return sum / static_cast<double>(pairs.size());
}

PairSet sequence_pairs(const std::string& name, const std::string& path, io::InputFormat format,
                       int step) {
  io::ReadOptions options;
  options.format = format;
  std::vector<io::Sequence> sequences = io::read_sequences(path, options);
  if (sequences.size() != 1 || !sequences[0].ground_truth)
    throw InputError(path, "expected one sequence with ground-truth poses");
  const io::Sequence& sequence = sequences[0];
  const std::size_t count = sequence.frames.size();
  if (step < 1 || count <= static_cast<std::size_t>(step))
    throw InputError(path, "has no pair of frames " + std::to_string(step) + " apart");

  PairSet set;
  set.name = name;
  for (const io::Frame& frame : sequence.frames)
    set.images.push_back({frame.image_path, 0, sequence.camera});
  const std::vector<Pose>& world_from_camera = *sequence.ground_truth;
  for (std::size_t i = 0; i + step < count; ++i) {
    const std::size_t j = i + step;
    set.pairs.push_back({i, j, world_from_camera[j].inverse() * world_from_camera[i],
                         sequence.frames[j].timestamp - sequence.frames[i].timestamp});
  }
  set.description = "pairs i -> i+" + std::to_string(step) + " of " + path + ", " +
                    std::to_string(sequence.camera.width) + "x" +
                    std::to_string(sequence.camera.height);
  return set;
}

PairSet superglue_pairs(const std::string& list, const std::string& image_dir) {
  constexpr std::size_t kFields = 2 + 2 + 9 + 9 + 16;
  PairSet set;
  set.name = std::filesystem::path(list).filename().string();
  std::map<std::string, std::size_t> known;  // one entry per image, rotation and camera
  const auto image_index = [&](std::string_view name, int rotation, const Camera& camera,
                               const std::string& where) {
    const std::string path = (std::filesystem::path(image_dir) / std::string(name)).string();
    const std::string key = path + '\n' + std::to_string(rotation) + '\n' +
                            std::to_string(camera.fx) + ' ' + std::to_string(camera.fy) + ' ' +
                            std::to_string(camera.cx) + ' ' + std::to_string(camera.cy);
    const auto found = known.find(key);
    if (found != known.end()) return found->second;
    if (!std::filesystem::is_regular_file(path)) throw InputError(where, "no image " + path);
    set.images.push_back({path, rotation, camera});
    return known[key] = set.images.size() - 1;
  };

  for (const io::TextLine& line : io::read_content_lines(list)) {
    const std::string where = io::at_line(list, line.number);
    const std::vector<std::string_view> fields = io::split_whitespace(line.text);
    if (fields.size() != kFields)
      throw InputError(where, "expected " + std::to_string(kFields) +
                                  " fields (name0 name1 rot0 rot1, K0 and K1 as 3x3, T_0to1 as "
                                  "4x4, row-major), found " +
                                  std::to_string(fields.size()));
    const Camera first_camera = pinhole(read_matrix(fields, 4, 3, 3, where, "K0"), where, "K0");
    const Camera second_camera = pinhole(read_matrix(fields, 13, 3, 3, where, "K1"), where, "K1");
    PosePair pair;
    pair.first = image_index(fields[0], quarter_turns(fields[2], where), first_camera, where);
    pair.second = image_index(fields[1], quarter_turns(fields[3], where), second_camera, where);
    pair.second_from_first = rigid(read_matrix(fields, 22, 4, 4, where, "T_0to1"), where);
    set.pairs.push_back(pair);
  }
  if (set.pairs.empty()) throw InputError(list, "holds no pairs");
  set.description = "pairs of " + list + ", images of " + image_dir + " at the size stored";
  return set;
}

cv::Mat load_upright(const PairImage& image, cv::Size& stored) {
  cv::Mat gray = io::load_gray(image.path);
  stored = gray.size();
  // np.rot90 turns counter-clockwise; cv::rotate's codes name the turn.
  static constexpr cv::RotateFlags kTurns[] = {cv::ROTATE_90_COUNTERCLOCKWISE, cv::ROTATE_180,
                                               cv::ROTATE_90_CLOCKWISE};
  if (image.rotation == 0) return gray;
  cv::Mat turned;
  cv::rotate(gray, turned, kTurns[image.rotation - 1]);
  return turned;
}

cv::Point2f unrotate(const cv::Point2f& p, int rotation, const cv::Size& stored) {
  const float w = static_cast<float>(stored.width - 1), h = static_cast<float>(stored.height - 1);
  switch (rotation) {
    case 1:  // counter-clockwise: stored (x, y) went to (y, w - x)
      return {w - p.y, p.x};
    case 2:
      return {w - p.x, h - p.y};
    case 3:  // clockwise: stored (x, y) went to (h - y, x)
      return {p.y, h - p.x};
    default:
      return p;
  }
}

std::vector<Match> in_first_camera(std::vector<Match> matches, const PairImage& first,
                                   const cv::Size& first_size, const PairImage& second,
                                   const cv::Size& second_size) {
  const bool same_camera = same_intrinsics(first.camera, second.camera);
  if (!same_camera && (first.camera.has_distortion() || second.camera.has_distortion()))
    throw std::invalid_argument("in_first_camera: two different cameras with distortion");
  const Eigen::Matrix3d second_to_first = first.camera.K() * second.camera.K().inverse();
  for (Match& m : matches) {
    m.a = unrotate(m.a, first.rotation, first_size);
    m.b = unrotate(m.b, second.rotation, second_size);
    if (same_camera) continue;
    const Eigen::Vector3d b = second_to_first * Eigen::Vector3d(m.b.x, m.b.y, 1.0);
    m.b = cv::Point2f(static_cast<float>(b.x() / b.z()), static_cast<float>(b.y() / b.z()));
  }
  return matches;
}

}  // namespace matchloc::bench
