// python: the `matchloc` module (pybind11). NumPy arrays in and out; errors in what the caller
// gave (InputError) become ValueError. Poses are 4x4 world_from_camera matrices (camera to world:
// x_world = T[:3, :3] x_camera + T[:3, 3]), the world being the first frame's camera, OpenCV's
// camera axes (x right, y down, z forward), metres.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <memory>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "core/error.h"
#include "eval/report.h"
#include "io/image.h"
#include "io/sequence.h"
#include "matchers/factory.h"
#include "matching/allocator.h"
#include "pipeline/odometry.h"
#include "pipeline/run_output.h"

namespace py = pybind11;

namespace matchloc::python {
namespace {

// Paths may be str or os.PathLike.
std::string path_of(const py::object& path) {
  return py::str(py::module_::import("os").attr("fspath")(path));
}

bool is_path(const py::handle& object) {
  return py::isinstance<py::str>(object) || py::hasattr(object, "__fspath__");
}

py::object json_to_python(const nlohmann::json& json) {
  return py::module_::import("json").attr("loads")(json.dump());
}

// An 8-bit image as a cv::Mat over the array's memory (no copy) when its rows are contiguous:
// (H, W) gray or (H, W, 3) RGB, as NumPy image libraries give them. ValueError otherwise.
cv::Mat image_view(const py::array& image, const char* name) {
  if (!image.dtype().is(py::dtype::of<std::uint8_t>())) {
    throw py::value_error(std::string(name) + ": expected dtype uint8, got " +
                          std::string(py::str(image.dtype())));
  }
  const bool gray = image.ndim() == 2;
  if (!(gray || (image.ndim() == 3 && image.shape(2) == 3)) || image.size() == 0) {
    std::string shape;
    for (py::ssize_t d = 0; d < image.ndim(); ++d)
      shape += (d ? ", " : "") + std::to_string(image.shape(d));
    throw py::value_error(std::string(name) +
                          ": expected a non-empty (H, W) or (H, W, 3) array, got shape (" + shape +
                          ")");
  }
  const py::ssize_t pixel = gray ? 1 : 3;
  if (image.strides(1) != pixel || (!gray && image.strides(2) != 1) || image.strides(0) < 0) {
    throw py::value_error(std::string(name) +
                          ": the rows must be contiguous (numpy.ascontiguousarray)");
  }
  return cv::Mat(static_cast<int>(image.shape(0)), static_cast<int>(image.shape(1)),
                 gray ? CV_8UC1 : CV_8UC3, const_cast<void*>(image.data()),
                 static_cast<std::size_t>(image.strides(0)));
}

// The gray image the pipeline works on: the view itself for a gray array, converted from RGB
// otherwise (the weights of cv::imread's own conversion, so that arrays and files agree).
cv::Mat gray_of(const cv::Mat& view) {
  if (view.channels() == 1) return view;
  cv::Mat gray;
  cv::cvtColor(view, gray, cv::COLOR_RGB2GRAY);
  return gray;
}

py::array_t<double> pose_array(const Pose& pose) {
  py::array_t<double> out({4, 4});
  const Eigen::Matrix4d T = pose.matrix();
  auto view = out.mutable_unchecked<2>();
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) view(r, c) = T(r, c);
  return out;
}

py::array_t<double> poses_array(const std::vector<Pose>& poses) {
  py::array_t<double> out({static_cast<py::ssize_t>(poses.size()), py::ssize_t{4}, py::ssize_t{4}});
  auto view = out.mutable_unchecked<3>();
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const Eigen::Matrix4d T = poses[i].matrix();
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) view(static_cast<py::ssize_t>(i), r, c) = T(r, c);
  }
  return out;
}

std::vector<Pose> poses_from_array(const py::array& array, const char* name) {
  if (array.ndim() != 3 || array.shape(1) != 4 || array.shape(2) != 4)
    throw py::value_error(std::string(name) + ": expected an (N, 4, 4) array of poses");
  const auto poses = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(array);
  if (!poses) throw py::value_error(std::string(name) + ": expected numbers");
  const auto view = poses.unchecked<3>();
  std::vector<Pose> out;
  for (py::ssize_t i = 0; i < view.shape(0); ++i) {
    Eigen::Matrix4d T;
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) T(r, c) = view(i, r, c);
    out.push_back(Pose::from_matrix(T));
  }
  return out;
}

py::dict trajectory_dict(const Trajectory& trajectory) {
  py::dict out;
  out["id"] = trajectory.id;
  out["stamps"] = py::array_t<double>(static_cast<py::ssize_t>(trajectory.stamps.size()),
                                      trajectory.stamps.data());
  out["poses"] = poses_array(trajectory.poses);
  out["names"] = trajectory.names;
  return out;
}

py::list pairs_list(const std::vector<PairReport>& pairs) {
  py::list out;
  for (const PairReport& pair : pairs) {
    py::dict d;
    d["from"] = pair.from;
    d["to"] = pair.to;
    d["dt"] = pair.dt;
    d["gap"] = pair.gap;
    d["path"] = to_string(pair.pose.path);
    d["scale_origin"] = to_string(pair.pose.scale_origin);
    d["inliers"] = pair.two_view.geometry ? pair.two_view.geometry->inliers.size() : 0;
    d["pose"] = pose_array(pair.pose.pose);  // camera_to_from_camera_from
    out.append(d);
  }
  return out;
}

// A camera from a camera.json path or a dict with its keys: fx, fy, cx, cy and optionally width,
// height, k1, k2, p1, p2, k3 and mount ({"height_m": ..., "down": [x, y, z]}).
Camera camera_of(const py::object& camera) {
  if (is_path(camera)) return io::read_camera_json(path_of(camera));
  if (!py::isinstance<py::dict>(camera))
    throw py::value_error("camera: expected a camera.json path or a dict with fx, fy, cx, cy");
  const std::string text = py::str(py::module_::import("json").attr("dumps")(camera));
  return io::parse_camera_json(text, "camera");
}

OdometryOptions odometry_options(double scale, std::optional<double> speed,
                                 std::optional<double> camera_height,
                                 const std::optional<std::string>& scale_source,
                                 const std::optional<std::string>& ba) {
  OdometryOptions options;
  if (ba) options.bundle.mode = parse_bundle_mode(*ba);
  HeuristicOptions& h = options.heuristics;
  h.constant_m = scale;
  if (speed) h.speed_mps = *speed;
  if (camera_height) options.mount = CameraMount{*camera_height};
  if (scale_source)
    h.scale_source = parse_scale_source(*scale_source);
  else if (camera_height)
    h.scale_source = ScaleSource::automatic;
  else if (speed)
    h.scale_source = ScaleSource::speed;
  options.validate();
  return options;
}

MatcherOptions matcher_options(int max_features, const std::string& device) {
  MatcherOptions options;
  options.max_features = max_features;
  options.device = device;
  return options;
}

// Stage 1 frame by frame (pipeline/odometry.h): the matcher is built once, each added frame is
// matched against the previous one.
class Odometry {
 public:
  Odometry(const py::object& camera, const std::string& matcher, double scale,
           std::optional<double> speed, std::optional<double> camera_height,
           std::optional<std::string> scale_source, std::optional<std::string> ba, int max_features,
           const std::string& device)
      : camera_(camera_of(camera)),
        matcher_(make_matcher(matcher, matcher_options(max_features, device))),
        options_(odometry_options(scale, speed, camera_height, scale_source, ba)) {
    // No static-region mask: it needs frames from the whole sequence.
    options_.mask.detect_static_regions = false;
    stream_.emplace(camera_, *matcher_, options_, std::vector<const PairStage*>{}, cv::Mat{},
                    "Odometry");
  }

  py::array_t<double> add(const py::array& image, double timestamp) {
    if (!stream_) throw py::value_error("Odometry.add: the stream has been finished");
    const cv::Mat view = image_view(image, "image");
    Pose pose;
    {
      py::gil_scoped_release release;
      // The stream keeps the frame while it is in its window, past this call: its own copy.
      cv::Mat gray = view.channels() == 1 ? view.clone() : gray_of(view);
      pose = stream_->add(std::move(gray), timestamp, next_index_);
    }
    ++next_index_;
    return pose_array(pose);
  }

  py::array_t<double> poses() const {
    return stream_ ? poses_array(stream_->poses()) : poses_array(finished_poses_);
  }

  py::dict finish() {
    if (!stream_) throw py::value_error("Odometry.finish: the stream has been finished");
    OdometryResult result;
    {
      py::gil_scoped_release release;
      result = stream_->finish();
    }
    stream_.reset();
    finished_poses_ = result.trajectory.poses;
    py::dict out = trajectory_dict(result.trajectory);
    out["pairs"] = pairs_list(result.pairs);
    out["warnings"] = result.warnings;
    return out;
  }

 private:
  Camera camera_;
  std::unique_ptr<Matcher> matcher_;
  OdometryOptions options_;
  std::optional<OdometryStream> stream_;
  std::size_t next_index_ = 0;
  std::vector<Pose> finished_poses_;
};

py::dict run(const py::object& input, const py::object& out, const std::string& matcher,
             const std::string& format, std::optional<std::string> frames, int every, int phase,
             double scale, std::optional<double> speed, std::optional<double> camera_height,
             std::optional<std::string> scale_source, std::optional<std::string> ba,
             bool static_mask, int max_features, const std::string& device, bool quiet) {
  RunRequest request;
  request.input = path_of(input);
  request.out_dir = path_of(out);
  request.read.format = io::parse_input_format(format);
  if (frames) request.read.frames = io::parse_frame_range(*frames);
  request.read.every = every;
  request.read.phase = phase;
  request.matcher = matcher;
  request.matcher_options = matcher_options(max_features, device);
  request.odometry = odometry_options(scale, speed, camera_height, scale_source, ba);
  request.odometry.mask.detect_static_regions = static_mask;
  request.quiet = quiet;
  RunSummary summary;
  {
    py::gil_scoped_release release;
    summary = run_to_folder(request);
  }
  py::dict result;
  py::list trajectories;
  for (const Trajectory& t : summary.estimates) trajectories.append(trajectory_dict(t));
  result["trajectories"] = trajectories;
  result["metrics"] = summary.metrics.is_null() ? py::none() : json_to_python(summary.metrics);
  result["written"] = summary.written;
  result["warnings"] = summary.warnings;
  return result;
}

Trajectory trajectory_of(const py::object& poses, const char* name) {
  Trajectory t;
  t.poses = poses_from_array(py::array::ensure(poses), name);
  for (std::size_t i = 0; i < t.poses.size(); ++i) t.stamps.push_back(static_cast<double>(i));
  return t;
}

py::object evaluate(const py::object& ground_truth, const py::object& estimate) {
  eval::EvalReport report;
  if (is_path(ground_truth) && is_path(estimate)) {
    const std::string gt = path_of(ground_truth), est = path_of(estimate);
    py::gil_scoped_release release;
    report = eval::evaluate_files(gt, est, eval::EvalOptions{});
  } else if (!is_path(ground_truth) && !is_path(estimate)) {
    // Arrays: pose i of one is pose i of the other.
    report = eval::evaluate({trajectory_of(ground_truth, "ground_truth")},
                            {trajectory_of(estimate, "estimate")}, eval::EvalOptions{});
  } else {
    throw py::value_error("evaluate: give two trajectory files or two (N, 4, 4) arrays");
  }
  return json_to_python(eval::to_json(report));
}

py::array_t<std::uint8_t> read_gray(const py::object& path) {
  const cv::Mat gray = io::load_gray(path_of(path));
  py::array_t<std::uint8_t> out({gray.rows, gray.cols});
  for (int r = 0; r < gray.rows; ++r)
    std::copy_n(gray.ptr<std::uint8_t>(r), gray.cols, out.mutable_data(r, 0));
  return out;
}

py::dict match(const py::array& image_a, const py::array& image_b, const std::string& matcher,
               int max_features, const std::string& device) {
  const cv::Mat a = image_view(image_a, "image_a"), b = image_view(image_b, "image_b");
  std::vector<Match> matches;
  {
    py::gil_scoped_release release;
    const std::unique_ptr<Matcher> m = make_matcher(matcher, matcher_options(max_features, device));
    const cv::Mat gray_a = gray_of(a), gray_b = gray_of(b);
    matches = m->match(*m->prepare(gray_a, {}), *m->prepare(gray_b, {}));
  }
  const auto n = static_cast<py::ssize_t>(matches.size());
  py::array_t<float> points_a({n, py::ssize_t{2}}), points_b({n, py::ssize_t{2}});
  py::array_t<float> confidence(n);
  py::array_t<int> index_a(n), index_b(n);
  auto pa = points_a.mutable_unchecked<2>(), pb = points_b.mutable_unchecked<2>();
  auto c = confidence.mutable_unchecked<1>();
  auto ia = index_a.mutable_unchecked<1>(), ib = index_b.mutable_unchecked<1>();
  for (py::ssize_t i = 0; i < n; ++i) {
    const Match& m = matches[static_cast<std::size_t>(i)];
    pa(i, 0) = m.a.x, pa(i, 1) = m.a.y, pb(i, 0) = m.b.x, pb(i, 1) = m.b.y;
    c(i) = m.confidence, ia(i) = m.index_a, ib(i) = m.index_b;
  }
  py::dict out;
  out["points_a"] = points_a;
  out["points_b"] = points_b;
  out["confidence"] = confidence;
  out["index_a"] = index_a;
  out["index_b"] = index_b;
  return out;
}

}  // namespace
}  // namespace matchloc::python

PYBIND11_MODULE(matchloc, m) {
  using namespace matchloc::python;
  using namespace pybind11::literals;
  m.doc() =
      "Monocular visual odometry from low-frequency video (matchloc). Poses are 4x4 "
      "world_from_camera matrices (x_world = T[:3, :3] @ x_camera + T[:3, 3]), the world being "
      "the first frame's camera, with OpenCV's camera axes (x right, y down, z forward), in "
      "metres. Images are uint8 (H, W) gray or (H, W, 3) RGB arrays. Errors in what is given "
      "raise ValueError.";
  // As the matchloc executable does at its start: freed blocks kept for reuse (the matchers'
  // large buffers would otherwise fault their pages in again for every frame: SIFT takes 40 %
  // longer), and the thread counts set, never left to the libraries' defaults.
  matchloc::keep_freed_memory_for_reuse();
  matchloc::configure_threads(static_cast<int>(std::max(1u, std::thread::hardware_concurrency())));
  m.def("set_threads", &matchloc::configure_threads, "threads"_a,
        "The worker threads of OpenCV, the BLAS library and LibTorch (default: one per core).");
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const matchloc::InputError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });

  py::class_<Odometry>(m, "Odometry",
                       "Stage 1 frame by frame: add() each frame as it arrives, finish() at the "
                       "end. No static-region mask (it needs the whole sequence: use run()).")
      .def(py::init<const py::object&, const std::string&, double, std::optional<double>,
                    std::optional<double>, std::optional<std::string>, std::optional<std::string>,
                    int, const std::string&>(),
           "camera"_a, "matcher"_a = "sift", "scale"_a = 10.0, "speed"_a = py::none(),
           "camera_height"_a = py::none(), "scale_source"_a = py::none(), "ba"_a = py::none(),
           "max_features"_a = 0, "device"_a = "cpu",
           "camera: a camera.json path or a dict of its keys (fx, fy, cx, cy[, width, height, k1, "
           "k2, "
           "p1, p2, k3, mount]). "
           "The translation per pair: scale metres (const), speed * dt (speed, m/s), or the "
           "ground under a camera camera_height metres high (auto); scale_source ('const', "
           "'speed', 'ground', 'auto') overrides the choice these imply. ba: the bundle "
           "adjustment, 'off', 'window' (the default where the build has Ceres) or 'full' (the "
           "whole sequence again at finish()).")
      .def("add", &Odometry::add, "image"_a, "timestamp"_a,
           "Adds the next frame (timestamp in seconds); returns its 4x4 world_from_camera pose as "
           "known now (the scale of the last few frames may still change).")
      .def_property_readonly("poses", &Odometry::poses,
                             "Every frame's pose as known now, an (N, 4, 4) array.")
      .def("finish", &Odometry::finish,
           "Ends the stream: a dict with stamps (N,), poses (N, 4, 4), pairs (one dict each: "
           "from, to, dt, path, scale_origin, inliers, pose = camera_to_from_camera_from) and "
           "warnings.");
  m.def("run", &run, "input"_a, "out"_a, "matcher"_a = "sift", "format"_a = "auto",
        "frames"_a = py::none(), "every"_a = 1, "phase"_a = 0, "scale"_a = 10.0,
        "speed"_a = py::none(), "camera_height"_a = py::none(), "scale_source"_a = py::none(),
        "ba"_a = py::none(), "static_mask"_a = true, "max_features"_a = 0, "device"_a = "cpu",
        "quiet"_a = true,
        "What `matchloc run INPUT -o OUT` does: reads the input (folder, KITTI, TUM, challenge "
        "CSV, images, video), runs stage 1 and writes OUT (scale, speed, camera_height, "
        "scale_source and ba as for Odometry). Returns a dict: trajectories (each: "
        "id, stamps, poses (N, 4, 4), names), metrics (as metrics.json, None without ground "
        "truth), written (paths), warnings.");
  m.def("evaluate", &evaluate, "ground_truth"_a, "estimate"_a,
        "The challenge metric, APE and RPE (as `matchloc eval --json`) of two trajectory files, "
        "or of two (N, 4, 4) world_from_camera arrays matched pose by pose.");
  m.def("read_gray", &read_gray, "path"_a,
        "An image file as the pipeline decodes it: a uint8 (H, W) gray array.");
  m.def("match", &match, "image_a"_a, "image_b"_a, "matcher"_a = "sift", "max_features"_a = 0,
        "device"_a = "cpu",
        "Matches two images: a dict of points_a, points_b ((N, 2) float32, pixels), confidence "
        "(N,) and the features' indices index_a, index_b (-1 for dense matchers).");
}
