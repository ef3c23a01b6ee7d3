#include "pipeline/run_config.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>

#include "core/error.h"
#include "core/pose.h"
#include "io/sha256.h"

namespace matchloc {
namespace {

using nlohmann::json;

json vector_json(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

json triangulation_json(const TriangulationOptions& t) {
  return {{"max_reprojection_px", t.max_reprojection_px}, {"min_parallax_deg", t.min_parallax_deg}};
}

// Reads one JSON object, key by key, into existing values (which keep their defaults where a
// key is absent), naming the file and the key's path in every error.
class ObjectReader {
 public:
  ObjectReader(const json& object, std::string file, std::string where)
      : object_(object), file_(std::move(file)), where_(std::move(where)) {
    if (!object_.is_object()) fail(where_.empty() ? "the file" : where_, "must be a JSON object");
  }
  ~ObjectReader() = default;

  template <typename T>
  void read(const std::string& key, T& value) {
    seen_.insert(key);
    const auto it = object_.find(key);
    if (it == object_.end() || it->is_null()) return;
    try {
      value = it->get<T>();
    } catch (const json::exception&) {
      fail(path(key), "has the wrong type (" + std::string(it->type_name()) + ")");
    }
  }
  void read(const std::string& key, Eigen::Vector3d& value) {
    std::vector<double> v;
    read(key, v);
    if (v.empty()) return;
    if (v.size() != 3) fail(path(key), "must be 3 numbers");
    value = Eigen::Vector3d(v[0], v[1], v[2]);
  }
  ObjectReader child(const std::string& key) {
    seen_.insert(key);
    static const json kEmpty = json::object();
    const auto it = object_.find(key);
    return {it == object_.end() || it->is_null() ? kEmpty : *it, file_, path(key)};
  }
  // Every key of the object must have been read.
  void finish() const {
    for (const auto& item : object_.items())
      if (!seen_.count(item.key())) fail(path(item.key()), "is not a known option");
  }
  [[noreturn]] void fail(const std::string& key, const std::string& problem) const {
    throw InputError(file_, "'" + key + "' " + problem);
  }
  std::string path(const std::string& key) const {
    return where_.empty() ? key : where_ + "." + key;
  }

 private:
  const json& object_;
  std::string file_, where_;
  std::set<std::string> seen_;
};

}  // namespace

json run_config_json(const RunRequest& request, const std::string& weights_file) {
  const MatcherOptions& m = request.matcher_options;
  const OdometryOptions& o = request.odometry;
  const TwoViewOptions& tv = o.two_view;
  const HeuristicOptions& h = o.heuristics;
  const ScaleOptions& sc = o.scale;
  const CameraEstimationOptions& ce = request.camera_estimation;
  json crop = nullptr;
  if (o.mask.crop) crop = {o.mask.crop->x, o.mask.crop->y, o.mask.crop->width, o.mask.crop->height};
  return {
      {"input", request.input},
      {"read",
       {{"format", io::to_string(request.read.format)},
        {"frames", io::to_string(request.read.frames)},
        {"every", request.read.every},
        {"phase", request.read.phase},
        // The inputs' own sources (images, video): null when not given.
        {"fps", request.read.fps ? json(*request.read.fps) : json(nullptr)},
        {"camera",
         request.read.camera ? json(io::to_string(*request.read.camera)) : json(nullptr)}}},
      {"matcher",
       {{"name", request.matcher},
        {"weights", weights_file},
        {"weights_sha256", weights_file.empty() ? "" : io::sha256_of_file(weights_file)},
        {"device", m.device},
        {"max_features", m.max_features},
        {"ratio", m.ratio},
        {"mutual", m.mutual},
        {"dense_grid_step", m.dense_grid_step},
        {"fb_tolerance_px", m.fb_tolerance_px},
        {"subpixel", m.refine},
        {"flow_iterations", m.flow_iterations}}},
      {"two_view",
       {{"ransac",
         {{"method", to_string(tv.ransac.method)},
          {"prob", tv.ransac.prob},
          {"threshold_px", tv.ransac.threshold_px},
          {"max_iterations", tv.ransac.max_iterations},
          {"max_sample_matches", tv.ransac.max_sample_matches}}},
        {"polish", {{"enabled", tv.polish.enabled}, {"widen_factor", tv.polish.widen_factor}}},
        {"stationary",
         {{"tolerance_px", tv.stationary.tolerance_px}, {"fraction", tv.stationary.fraction}}},
        {"planar_seed",
         {{"enabled", tv.planar.enabled},
          {"heading", vector_json(tv.planar.heading)},
          {"iterations", tv.planar.iterations},
          {"seed_deviation_deg", tv.planar.seed_deviation_deg},
          {"min_inlier_ratio", tv.planar.min_inlier_ratio},
          {"plausible_inliers", tv.planar.plausible_inliers},
          {"forwards_inliers", tv.planar.forwards_inliers},
          {"max_deviation_deg", tv.planar.max_deviation_deg},
          {"max_forward_turn_deg", tv.planar.max_forward_turn_deg}}},
        {"min_confidence", tv.min_confidence},
        {"min_confident_matches", tv.min_confident_matches},
        {"min_inliers", tv.min_inliers}}},
      {"heuristics",
       {{"scale_source", to_string(h.scale_source)},
        {"constant_m", h.constant_m},
        {"speed_mps", h.speed_mps},
        {"no_overlap",
         {{"axis", vector_json(h.no_overlap.axis)},
          {"angle", h.no_overlap.angle},
          {"heading", vector_json(h.no_overlap.heading)},
          {"rule", to_string(h.no_overlap.policy)},
          {"min_rotation_inliers", h.no_overlap.min_rotation_inliers},
          {"min_rotation_fraction", h.no_overlap.min_rotation_fraction},
          {"rotation_translation_fraction", h.no_overlap.rotation_translation_fraction},
          {"turn_pairs", h.no_overlap.turn_pairs},
          {"min_turn_rate_deg_s", h.no_overlap.min_turn_rate_deg_s},
          {"max_axis_deviation_deg", h.no_overlap.max_axis_deviation_deg},
          {"lost_overlap_fov_fraction", h.no_overlap.lost_overlap_fov_fraction},
          {"contradicted_inliers", h.no_overlap.contradicted_inliers}}}}},
      {"scale",
       {{"ground",
         {{"min_depression_deg", sc.ground.min_depression_deg},
          {"fit_normal", sc.ground.fit_normal},
          {"normal_from_travel", sc.ground.normal_from_travel},
          {"max_normal_deviation_deg", sc.ground.max_normal_deviation_deg},
          {"inlier_tolerance", sc.ground.inlier_tolerance},
          {"min_inliers", sc.ground.min_inliers},
          {"max_below_fraction", sc.ground.max_below_fraction},
          {"max_standard_error", sc.ground.max_standard_error},
          {"weak_min_inliers", sc.ground.weak_min_inliers},
          {"iterations", sc.ground.iterations},
          {"triangulation", triangulation_json(sc.ground.triangulation)}}},
        {"carried",
         {{"min_points", sc.carried.min_points},
          {"max_standard_error", sc.carried.max_standard_error},
          {"triangulation", triangulation_json(sc.carried.triangulation)}}},
        {"chain", {{"cauchy_sigmas", sc.chain.cauchy_sigmas}, {"iterations", sc.chain.iterations}}},
        {"ground_sigma", sc.ground_sigma},
        {"carried_sigma", sc.carried_sigma},
        {"weak_ratio_sigma", sc.weak_ratio_sigma},
        {"weak_ground_sigma", sc.weak_ground_sigma},
        {"assumed_sigma", sc.assumed_sigma},
        {"whole_sequence", sc.whole_sequence},
        {"max_assumed_gap_s", sc.max_assumed_gap_s},
        {"max_lateral_acceleration", sc.max_lateral_acceleration},
        {"prior_sigma", sc.prior_sigma},
        {"max_speed_change", sc.max_speed_change},
        {"window_frames", sc.window_frames}}},
      {"bundle",
       {{"mode", to_string(o.bundle.mode)},
        {"window_frames", o.bundle.window_frames},
        {"loss_px", o.bundle.solver.loss_px},
        {"max_iterations", o.bundle.solver.max_iterations},
        {"sequence_max_iterations", o.bundle.sequence_max_iterations},
        {"max_points", o.bundle.solver.max_points},
        {"length_sigma", o.bundle.solver.length_sigma},
        {"min_length_sigma_m", o.bundle.solver.min_length_sigma_m},
        {"triangulation", triangulation_json(o.bundle.triangulation)},
        {"heuristic_rotation_sigma", o.bundle.heuristic_rotation_sigma},
        {"heuristic_translation_sigma", o.bundle.heuristic_translation_sigma},
        {"stationary_translation_sigma_m", o.bundle.stationary_translation_sigma_m},
        {"weak_pair_inliers", o.bundle.weak_pair_inliers},
        {"weak_pair_rotation_sigma", o.bundle.weak_pair_rotation_sigma}}},
      {"mount", o.mount ? json{{"height_m", o.mount->height_m},
                               {"down", vector_json(o.mount->down)},
                               {"reference_from_camera_deg",
                                vector_json(o.mount->reference_from_camera * (180 / kPi))}}
                        : json(nullptr)},
      {"mask",
       {{"detect_static_regions", o.mask.detect_static_regions},
        {"mask_path", o.mask.mask_path},
        {"crop", crop}}},
      {"gap_threshold_s", o.gap_threshold_s},
      {"window_frames", o.window_frames},
      {"camera_estimation",
       {{"pairs", ce.pairs},
        {"max_pairs", ce.max_pairs},
        {"focal",
         {{"min_fov_deg", ce.focal.min_fov_deg},
          {"max_fov_deg", ce.focal.max_fov_deg},
          {"scan_steps", ce.focal.scan_steps},
          {"threshold_px", ce.focal.threshold_px},
          {"min_inliers", ce.focal.min_inliers},
          {"tolerance", ce.focal.tolerance},
          {"min_confidence", ce.focal.min_confidence},
          {"principal_point_range", ce.focal.principal_point_range}}}}},
      {"refiner",
       request.refiner_model.empty()
           ? json(nullptr)
           : json{{"model", request.refiner_model},
                  {"use", request.refiner_use},
                  {"sha256", io::sha256_of_file(refiner_description_file(request.refiner_model))}}},
      {"output_format", io::to_string(request.output_format)},
      {"save_matches", request.save_matches}};
}

std::string refiner_description_file(const std::string& model_dir) {
  return (std::filesystem::path(model_dir) / "refiner.json").string();
}

RunRequest read_run_config(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "cannot read the run configuration");
  json root;
  try {
    root = json::parse(in);
  } catch (const json::exception& e) {
    throw InputError(path, std::string("is not valid JSON: ") + e.what());
  }
  return run_config_from_json(root, path);
}

RunRequest run_config_from_json(const json& root, const std::string& path) {
  RunRequest request;
  ObjectReader top(root, path, "");
  top.read("input", request.input);

  ObjectReader read = top.child("read");
  std::string format = io::to_string(request.read.format),
              frames = io::to_string(request.read.frames);
  read.read("format", format);
  read.read("frames", frames);
  read.read("every", request.read.every);
  read.read("phase", request.read.phase);
  double fps = std::nan("");  // null or absent: not given
  std::string camera;
  read.read("fps", fps);
  read.read("camera", camera);
  read.finish();
  if (!std::isnan(fps)) request.read.fps = fps;
  if (!camera.empty()) request.read.camera = io::parse_camera_flag(camera);

  MatcherOptions& m = request.matcher_options;
  ObjectReader matcher = top.child("matcher");
  std::string sha256;
  matcher.read("name", request.matcher);
  matcher.read("weights", m.weights);
  matcher.read("weights_sha256", sha256);
  matcher.read("device", m.device);
  matcher.read("max_features", m.max_features);
  matcher.read("ratio", m.ratio);
  matcher.read("mutual", m.mutual);
  matcher.read("dense_grid_step", m.dense_grid_step);
  matcher.read("fb_tolerance_px", m.fb_tolerance_px);
  matcher.read("subpixel", m.refine);
  matcher.read("flow_iterations", m.flow_iterations);
  matcher.finish();
  if (!sha256.empty() && !m.weights.empty() && io::sha256_of_file(m.weights) != sha256)
    matcher.fail("matcher.weights", "'" + m.weights + "' no longer has the SHA-256 " + sha256);

  OdometryOptions& o = request.odometry;
  TwoViewOptions& tv = o.two_view;
  ObjectReader two_view = top.child("two_view");
  ObjectReader ransac = two_view.child("ransac");
  std::string method = to_string(tv.ransac.method);
  ransac.read("method", method);
  ransac.read("prob", tv.ransac.prob);
  ransac.read("threshold_px", tv.ransac.threshold_px);
  ransac.read("max_iterations", tv.ransac.max_iterations);
  ransac.read("max_sample_matches", tv.ransac.max_sample_matches);
  ransac.finish();
  ObjectReader polish = two_view.child("polish");
  polish.read("enabled", tv.polish.enabled);
  polish.read("widen_factor", tv.polish.widen_factor);
  polish.finish();
  ObjectReader stationary = two_view.child("stationary");
  stationary.read("tolerance_px", tv.stationary.tolerance_px);
  stationary.read("fraction", tv.stationary.fraction);
  stationary.finish();
  ObjectReader planar = two_view.child("planar_seed");
  planar.read("enabled", tv.planar.enabled);
  planar.read("heading", tv.planar.heading);
  planar.read("iterations", tv.planar.iterations);
  planar.read("seed_deviation_deg", tv.planar.seed_deviation_deg);
  planar.read("min_inlier_ratio", tv.planar.min_inlier_ratio);
  planar.read("plausible_inliers", tv.planar.plausible_inliers);
  planar.read("forwards_inliers", tv.planar.forwards_inliers);
  planar.read("max_deviation_deg", tv.planar.max_deviation_deg);
  planar.read("max_forward_turn_deg", tv.planar.max_forward_turn_deg);
  planar.finish();
  two_view.read("min_confidence", tv.min_confidence);
  two_view.read("min_confident_matches", tv.min_confident_matches);
  two_view.read("min_inliers", tv.min_inliers);
  two_view.finish();

  HeuristicOptions& h = o.heuristics;
  ObjectReader heuristics = top.child("heuristics");
  std::string scale_source = to_string(h.scale_source);
  heuristics.read("scale_source", scale_source);
  heuristics.read("constant_m", h.constant_m);
  heuristics.read("speed_mps", h.speed_mps);
  ObjectReader no_overlap = heuristics.child("no_overlap");
  no_overlap.read("axis", h.no_overlap.axis);
  no_overlap.read("angle", h.no_overlap.angle);
  no_overlap.read("heading", h.no_overlap.heading);
  std::string rule = to_string(h.no_overlap.policy);
  no_overlap.read("rule", rule);
  h.no_overlap.policy = parse_no_overlap_policy(rule);
  no_overlap.read("min_rotation_inliers", h.no_overlap.min_rotation_inliers);
  no_overlap.read("min_rotation_fraction", h.no_overlap.min_rotation_fraction);
  no_overlap.read("rotation_translation_fraction", h.no_overlap.rotation_translation_fraction);
  no_overlap.read("turn_pairs", h.no_overlap.turn_pairs);
  no_overlap.read("min_turn_rate_deg_s", h.no_overlap.min_turn_rate_deg_s);
  no_overlap.read("max_axis_deviation_deg", h.no_overlap.max_axis_deviation_deg);
  no_overlap.read("lost_overlap_fov_fraction", h.no_overlap.lost_overlap_fov_fraction);
  no_overlap.read("contradicted_inliers", h.no_overlap.contradicted_inliers);
  no_overlap.finish();
  heuristics.finish();

  ScaleOptions& sc = o.scale;
  ObjectReader scale = top.child("scale");
  const auto read_triangulation = [](ObjectReader&& reader, TriangulationOptions& t) {
    reader.read("max_reprojection_px", t.max_reprojection_px);
    reader.read("min_parallax_deg", t.min_parallax_deg);
    reader.finish();
  };
  ObjectReader ground = scale.child("ground");
  ground.read("min_depression_deg", sc.ground.min_depression_deg);
  ground.read("fit_normal", sc.ground.fit_normal);
  ground.read("normal_from_travel", sc.ground.normal_from_travel);
  ground.read("max_normal_deviation_deg", sc.ground.max_normal_deviation_deg);
  ground.read("inlier_tolerance", sc.ground.inlier_tolerance);
  ground.read("min_inliers", sc.ground.min_inliers);
  ground.read("max_below_fraction", sc.ground.max_below_fraction);
  ground.read("max_standard_error", sc.ground.max_standard_error);
  ground.read("weak_min_inliers", sc.ground.weak_min_inliers);
  ground.read("iterations", sc.ground.iterations);
  read_triangulation(ground.child("triangulation"), sc.ground.triangulation);
  ground.finish();
  ObjectReader carried = scale.child("carried");
  carried.read("min_points", sc.carried.min_points);
  carried.read("max_standard_error", sc.carried.max_standard_error);
  read_triangulation(carried.child("triangulation"), sc.carried.triangulation);
  carried.finish();
  ObjectReader chain = scale.child("chain");
  chain.read("cauchy_sigmas", sc.chain.cauchy_sigmas);
  chain.read("iterations", sc.chain.iterations);
  chain.finish();
  scale.read("ground_sigma", sc.ground_sigma);
  scale.read("carried_sigma", sc.carried_sigma);
  scale.read("weak_ratio_sigma", sc.weak_ratio_sigma);
  scale.read("weak_ground_sigma", sc.weak_ground_sigma);
  scale.read("assumed_sigma", sc.assumed_sigma);
  scale.read("whole_sequence", sc.whole_sequence);
  scale.read("max_assumed_gap_s", sc.max_assumed_gap_s);
  scale.read("max_lateral_acceleration", sc.max_lateral_acceleration);
  scale.read("prior_sigma", sc.prior_sigma);
  scale.read("max_speed_change", sc.max_speed_change);
  scale.read("window_frames", sc.window_frames);
  scale.finish();
  BundleOptions& ba = o.bundle;
  ObjectReader bundle = top.child("bundle");
  std::string bundle_mode = to_string(ba.mode);
  bundle.read("mode", bundle_mode);
  bundle.read("window_frames", ba.window_frames);
  bundle.read("loss_px", ba.solver.loss_px);
  bundle.read("max_iterations", ba.solver.max_iterations);
  bundle.read("sequence_max_iterations", ba.sequence_max_iterations);
  bundle.read("max_points", ba.solver.max_points);
  bundle.read("length_sigma", ba.solver.length_sigma);
  bundle.read("min_length_sigma_m", ba.solver.min_length_sigma_m);
  read_triangulation(bundle.child("triangulation"), ba.triangulation);
  bundle.read("heuristic_rotation_sigma", ba.heuristic_rotation_sigma);
  bundle.read("heuristic_translation_sigma", ba.heuristic_translation_sigma);
  bundle.read("stationary_translation_sigma_m", ba.stationary_translation_sigma_m);
  bundle.read("weak_pair_inliers", ba.weak_pair_inliers);
  bundle.read("weak_pair_rotation_sigma", ba.weak_pair_rotation_sigma);
  bundle.finish();
  if (root.contains("mount") && !root.at("mount").is_null()) {
    ObjectReader mount = top.child("mount");
    CameraMount m;
    m.height_m = 0;
    mount.read("height_m", m.height_m);
    mount.read("down", m.down);
    Eigen::Vector3d reference_deg = Eigen::Vector3d::Zero();
    mount.read("reference_from_camera_deg", reference_deg);
    m.reference_from_camera = reference_deg * (kPi / 180);
    mount.finish();
    o.mount = m;
  } else {
    top.child("mount");
  }

  ObjectReader mask = top.child("mask");
  std::vector<int> crop;
  mask.read("detect_static_regions", o.mask.detect_static_regions);
  mask.read("mask_path", o.mask.mask_path);
  mask.read("crop", crop);
  mask.finish();
  if (!crop.empty()) {
    if (crop.size() != 4 || crop[2] <= 0 || crop[3] <= 0)
      mask.fail("mask.crop", "must be [x, y, width, height] with a positive size");
    o.mask.crop = cv::Rect(crop[0], crop[1], crop[2], crop[3]);
  }
  top.read("gap_threshold_s", o.gap_threshold_s);
  top.read("window_frames", o.window_frames);
  CameraEstimationOptions& ce = request.camera_estimation;
  ObjectReader camera_estimation = top.child("camera_estimation");
  camera_estimation.read("pairs", ce.pairs);
  camera_estimation.read("max_pairs", ce.max_pairs);
  ObjectReader focal = camera_estimation.child("focal");
  focal.read("min_fov_deg", ce.focal.min_fov_deg);
  focal.read("max_fov_deg", ce.focal.max_fov_deg);
  focal.read("scan_steps", ce.focal.scan_steps);
  focal.read("threshold_px", ce.focal.threshold_px);
  focal.read("min_inliers", ce.focal.min_inliers);
  focal.read("tolerance", ce.focal.tolerance);
  focal.read("min_confidence", ce.focal.min_confidence);
  focal.read("principal_point_range", ce.focal.principal_point_range);
  focal.finish();
  camera_estimation.finish();
  ObjectReader refiner = top.child("refiner");
  std::string refiner_sha256;
  refiner.read("model", request.refiner_model);
  refiner.read("use", request.refiner_use);
  refiner.read("sha256", refiner_sha256);
  refiner.finish();
  if (!request.refiner_model.empty()) {
    const std::string description = refiner_description_file(request.refiner_model);
    if (!std::filesystem::exists(description))
      refiner.fail("refiner.model", "'" + request.refiner_model + "' holds no refiner.json");
    if (!refiner_sha256.empty() && io::sha256_of_file(description) != refiner_sha256)
      refiner.fail("refiner.model",
                   "'" + description + "' no longer has the SHA-256 " + refiner_sha256);
  }
  std::string output_format = io::to_string(request.output_format);
  top.read("output_format", output_format);
  top.read("save_matches", request.save_matches);
  top.finish();

  // The enums and the ranges, each error naming this file.
  try {
    request.read.format = io::parse_input_format(format);
    request.read.frames = io::parse_frame_range(frames, "read.frames");
    tv.ransac.method = parse_robust_method(method);
    h.scale_source = parse_scale_source(scale_source);
    ba.mode = parse_bundle_mode(bundle_mode);
    request.output_format = io::parse_trajectory_format(output_format);
    o.validate();
    ce.validate();
  } catch (const InputError& e) {
    throw InputError(path, e.what());
  }
  return request;
}

}  // namespace matchloc
