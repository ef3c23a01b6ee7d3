#include "stage2/inputs/pair_inputs.h"

#include <algorithm>
#include <deque>
#include <limits>
#include <memory>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "core/error.h"
#include "depth/match_flow.h"
#include "matchers/factory.h"
#include "pose/heuristics.h"

namespace matchloc::stage2 {
namespace {

struct Builder {
  const io::Sequence& sequence;
  const Matcher& matcher;
  const OdometryOptions& odometry;
  const PairInputOptions& options;
  PairSampleMaker maker;

  PairInput make(const WindowFrame& a, const WindowFrame& b, int step, const Camera& camera,
                 const std::vector<Match>& matches, const TwoViewResult& two_view,
                 const PairPose& stage1) const {
    PairInput input;
    input.from = a.index;
    input.to = b.index;
    input.step = step;
    input.path = stage1.path;
    input.sample = maker.make(a, b, camera, matches, two_view, stage1.pose);
    if (sequence.ground_truth)
      input.sample.target =
          (*sequence.ground_truth)[b.index].inverse() * (*sequence.ground_truth)[a.index];
    return input;
  }
};

// Captures each pair as it enters the window (the pipeline's matches, measurement and pose)
// and measures the longer steps from the frames it keeps.
class CaptureStage final : public PairStage {
 public:
  CaptureStage(const Builder& builder, PairInputs& out) : builder_(builder), out_(out) {
    for (int k : builder.options.steps) max_step_ = std::max(max_step_, k);
  }
  std::string name() const override { return "stage2-inputs"; }
  void process(FrameWindow& window, const Camera& camera) const override {
    const WindowPair& pair = window.pairs().back();
    const auto& frames = window.frames();
    if (history_.empty()) history_.push_back(frames[frames.size() - 2]);
    history_.push_back(frames.back());
    while (history_.size() > static_cast<std::size_t>(max_step_) + 1) history_.pop_front();
    const WindowFrame& b = history_.back();
    for (int k : builder_.options.steps) {
      if (k == 1) {
        out_.pairs.push_back(builder_.make(history_[history_.size() - 2], b, 1, camera,
                                           pair.matches, pair.report.two_view, pair.report.pose));
      } else if (history_.size() > static_cast<std::size_t>(k)) {
        const WindowFrame& a = history_[history_.size() - 1 - static_cast<std::size_t>(k)];
        const std::vector<Match> matches = builder_.matcher.match(*a.features, *b.features);
        // k frames apart: a gap where the interval is above the pipeline's gap threshold.
        const PairSpan span = b.timestamp - a.timestamp > builder_.odometry.gap_threshold_s
                                  ? PairSpan::gap
                                  : PairSpan::interval;
        const TwoViewResult two_view =
            estimate_two_view(matches, camera, builder_.odometry.two_view, span);
        const PairPose pose =
            apply_heuristics(two_view, b.timestamp - a.timestamp, builder_.odometry.heuristics);
        out_.pairs.push_back(builder_.make(a, b, k, camera, matches, two_view, pose));
      }
    }
  }

 private:
  const Builder& builder_;
  PairInputs& out_;
  int max_step_ = 1;
  mutable std::deque<WindowFrame> history_;
};

}  // namespace

PairSampleMaker::PairSampleMaker(const PairInputOptions& options, double min_confidence)
    : options_(options), min_confidence_(min_confidence) {
  options_.validate();
  depth_ = make_depth_estimator(options_.depth, options_.triangulation);
  if (options_.flow == "raft") raft_ = make_flow_estimator("raft");
}

cv::Mat PairSampleMaker::flow(const cv::Mat& a, const cv::Mat& b, const std::vector<Match>& matches,
                              const TwoViewResult& two_view) const {
  if (raft_) return raft_->estimate(a, b);
  if (options_.flow == "dis") {
    cv::Mat flow;
    cv::DISOpticalFlow::create(cv::DISOpticalFlow::PRESET_MEDIUM)->calc(a, b, flow);
    return flow;
  }
  std::vector<int> use;
  if (two_view.geometry) {
    use = two_view.geometry->inliers;
  } else {
    for (std::size_t i = 0; i < matches.size(); ++i)
      if (matches[i].confidence >= min_confidence_) use.push_back(static_cast<int>(i));
  }
  return flow_from_matches(matches, use, a.size(), options_.flow_densify);
}

PairSample PairSampleMaker::make(const WindowFrame& a, const WindowFrame& b, const Camera& camera,
                                 const std::vector<Match>& matches, const TwoViewResult& two_view,
                                 const Pose& stage1) const {
  PairSample s;
  s.image_a = a.gray;
  s.image_b = b.gray;
  s.camera = camera;
  s.camera.width = a.gray.cols;
  s.camera.height = a.gray.rows;
  const MeasuredGeometry* geometry = two_view.geometry ? &*two_view.geometry : nullptr;
  s.depth_a = depth_->estimate({a.gray, s.camera, &matches, geometry, PairSide::a});
  s.depth_b = depth_->estimate({b.gray, s.camera, &matches, geometry, PairSide::b});
  s.flow = flow(a.gray, b.gray, matches, two_view);
  s.dt = b.timestamp - a.timestamp;
  s.stage1 = stage1;
  return resize_sample(s, options_.size);
}

void PairInputOptions::validate() const {
  // The name only: a learned model is loaded when the inputs are made, not to check options.
  const std::vector<std::string> depths = depth_estimator_names();
  if (std::find(depths.begin(), depths.end(), depth) == depths.end() &&
      !is_monocular_depth_model(depth))
    make_depth_estimator(depth, triangulation);  // InputError listing the known names
  triangulation.validate();
  if (flow != "matches" && flow != "dis" && flow != "raft")
    throw InputError("--flow", "unknown flow source '" + flow + "' (known: matches, dis, raft)");
  if (size.width < 8 || size.height < 8)
    throw InputError("--input-size", "the network input must be at least 8x8");
  if (steps.empty()) throw InputError("--steps", "at least one step");
  for (int k : steps)
    if (k < 1 || k > 100) throw InputError("--steps", "each step must be in 1..100");
  for (std::size_t i = 0; i < steps.size(); ++i)
    for (std::size_t j = i + 1; j < steps.size(); ++j)
      if (steps[i] == steps[j]) throw InputError("--steps", "a step is given twice");
  flow_densify.validate();
}

nlohmann::json to_json(const PairInputOptions& o) {
  const auto densify = [](const DensifyOptions& d) {
    return nlohmann::json{{"cell_px", d.cell_px},
                          {"smooth_cells", d.smooth_cells},
                          {"max_distance_px", d.max_distance_px}};
  };
  return {{"depth", o.depth},
          {"flow", o.flow},
          {"size", {o.size.width, o.size.height}},
          {"steps", o.steps},
          {"triangulation",
           {{"max_reprojection_px", o.triangulation.points.max_reprojection_px},
            {"min_parallax_deg", o.triangulation.points.min_parallax_deg},
            {"densify", densify(o.triangulation.densify)}}},
          {"flow_densify", densify(o.flow_densify)}};
}

PairInputs build_pair_inputs(const io::Sequence& sequence, const Matcher& matcher,
                             const OdometryOptions& odometry, const PairInputOptions& options,
                             const InputProgress& progress) {
  options.validate();
  const Builder builder{sequence, matcher, odometry, options,
                        PairSampleMaker(options, odometry.two_view.min_confidence)};
  PairInputs out;
  const CaptureStage stage(builder, out);
  OdometryOptions stage1 = odometry;
  if (progress) stage1.on_progress = progress;
  OdometryResult result = run_odometry(sequence, matcher, stage1, {&stage});
  out.warnings = std::move(result.warnings);
  for (const PairInput& input : out.pairs) validate(input.sample, "stage2 inputs");
  return out;
}

}  // namespace matchloc::stage2
