// pipeline: stage 1, frame by frame (OdometryStream) and over a sequence (run_odometry): each
// frame decoded and prepared once, static regions masked, each consecutive pair estimated, given
// its pose by the stages after it, and the trajectory composed.
#pragma once

#include <functional>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/trajectory.h"
#include "io/sequence.h"
#include "matching/matcher.h"
#include "pipeline/bundle_stage.h"
#include "pipeline/scale_stage.h"
#include "pipeline/window.h"

namespace matchloc {

// Where features may be found: a manual mask, a crop, and the static regions (the vehicle's own
// body) detected over frames sampled across the sequence.
struct MaskOptions {
  bool detect_static_regions = true;
  std::string mask_path;         // manual mask: non-zero where features are allowed
  std::optional<cv::Rect> crop;  // features only inside this rectangle (pixel coordinates kept)
};

// The mask of the manual mask file and the crop alone (the static regions need frames from the
// whole sequence: run_odometry adds them): non-zero where features may be found. InputError for
// a mask file that cannot be read or is of another size, and for a crop outside the image.
cv::Mat manual_mask(const MaskOptions& options, const cv::Size& size);

// A frame's features prepared before it reached the stream, under the stream's mask (the
// camera's estimation prepares the first frames: pipeline/camera_estimation.h), and what that
// took, for the pair's timings.
struct PreparedFeatures {
  std::shared_ptr<const FrameFeatures> features;
  double ms = 0;
};

// What run_odometry needs before its first pair, found once: the mask of `size` frames (the
// manual one, the crop, and the static regions of frames sampled across the sequence), the
// share of the image it masks as static, and any frames already prepared under it, by their
// place in sequence.frames (none: run_odometry prepares every frame). InputError for an unusable
// manual mask or crop.
struct SequenceStart {
  cv::Mat mask;
  double static_fraction = 0;
  std::vector<PreparedFeatures> prepared;
};
SequenceStart start_sequence(const io::Sequence& sequence, const cv::Size& size,
                             const MaskOptions& options);

struct OdometryOptions {
  TwoViewOptions two_view;
  HeuristicOptions heuristics;
  ScaleOptions scale;    // with heuristics.scale_source ground or automatic
  BundleOptions bundle;  // the last stage, after the `stages` given to the stream
  // The camera's mount, over the sequence camera's own (camera.json "mount"); the ground scale
  // source needs one of them.
  std::optional<CameraMount> mount;
  MaskOptions mask;
  double gap_threshold_s = 5.0;  // a pair longer than this is flagged as a gap
  // Frames the stages see (2: the newest pair only); at least scale.window_frames with the
  // automatic scale source, which solves the lengths over its window.
  std::size_t window_frames = 2;
  // Called after each pair with (pairs done, pairs total).
  std::function<void(std::size_t, std::size_t)> on_progress;
  // Called once per pair as it enters the window, measured and before any stage, while both of
  // its frames are held: to look at what the pair rests on (its matches over the two images)
  // without keeping every frame for the end of the run.
  std::function<void(const WindowFrame& from, const WindowFrame& to, const WindowPair& pair)>
      on_pair_measured;
  // Throws InputError naming the option that is out of range.
  void validate() const;
};

struct OdometryResult {
  Trajectory trajectory;                 // world_from_camera, world = first usable camera
  std::vector<std::size_t> frame_index;  // sequence frame of each trajectory pose
  std::vector<PairReport> pairs;
  std::vector<std::string> warnings;  // skipped frames and the like, one line each
  double static_fraction = 0;         // share of the image masked as static
  std::optional<BundleAdjustmentSummary> sequence_bundle;  // --ba full's, at the end
};

// Stage 1 frame by frame, for frames that arrive one at a time (the Python module's
// Odometry.add) and for run_odometry, which feeds it a sequence's frames: one code path, so that
// a stream gives exactly a batch run's poses. Each new frame is prepared once, matched against
// the previous one, measured (pose/two_view.h), then given its pose by the heuristics, by the
// scale stage where the scale source asks for it, by the `stages`, in their order, and by the
// bundle adjustment where options.bundle asks for it, over a window of options.window_frames
// frames (more where the scale or the adjustment needs them). The matcher and the stages must
// outlive the stream.
class OdometryStream {
 public:
  // `mask`: non-zero where features may be found, the frames' size (empty: everywhere); the
  // static regions need frames from the whole sequence, so a stream is given them. `source`
  // names the input in errors and warnings. Throws InputError for invalid options, a mask or
  // a camera of another size than the frames (checked at the first), and for the ground scale
  // source without a camera mount (options.mount, else camera.mount).
  OdometryStream(const Camera& camera, const Matcher& matcher, const OdometryOptions& options,
                 std::vector<const PairStage*> stages = {}, cv::Mat mask = {},
                 std::string source = "stream");

  // The next frame (8-bit gray, kept while it is in the window: not copied), its timestamp and
  // its index in the input (a skipped index marks the pair as a gap), with the time it took to
  // decode, and its features where they were prepared already (under this stream's mask; empty:
  // prepared here). Returns its world_from_camera pose as known now: later frames may still amend
  // it while it is in the window. InputError for an empty or non-gray image, one of another size
  // than the first, an index that does not increase or a timestamp that is not finite.
  Pose add(cv::Mat gray, double timestamp, std::size_t index, double decode_ms = 0,
           PreparedFeatures prepared = {});

  std::size_t frames() const { return stamps_.size(); }
  // Every frame's world_from_camera pose as known now (world = the first frame's camera).
  std::vector<Pose> poses() const;
  // Ends the stream: the pairs still in the window leave it and, with the automatic scale and
  // no `stages`, the lengths are solved once more over all of them (ScaleOptions::
  // whole_sequence); with --ba full the whole sequence is then adjusted at once. The trajectory
  // has stamps, no names. InputError with fewer than two
  // frames. The stream takes no frames after this.
  OdometryResult finish();

 private:
  // The relative poses of every pair so far: those that left the window, then those in it.
  std::vector<Pose> relative_poses() const;

  const Camera camera_;
  const Matcher& matcher_;
  const OdometryOptions options_;
  const std::vector<const PairStage*> stages_;
  const cv::Mat mask_;
  const std::string source_;
  // Before scale_: its construction may add a warning.
  OdometryResult result_;  // the pairs that left the window, the warnings
  const HeuristicStage heuristics_;
  std::optional<ScaleStage> scale_;
  std::optional<BundleStage> bundle_;
  bool solved_window_ = false;  // the automatic scale, solved over its window
  FrameWindow window_;
  // --ba full: every pair's matches, for the adjustment of the whole sequence at its end.
  std::vector<std::vector<Match>> sequence_matches_;
  std::vector<double> stamps_;
  bool finished_ = false;
};

// Stage 1 over a sequence with a matcher built once by the caller (weights are loaded once per
// process, not per sequence): decodes each frame once and feeds it to an OdometryStream, with the
// mask of the static regions detected over frames sampled across the sequence (start's, with
// the frames it prepared, when given: its mask must be of the frames' size). Throws
// InputError when the sequence has fewer than two frames, the mask file is unusable, the ground
// scale source has no camera mount, or no two frames can be decoded; a single unreadable frame
// is skipped with a warning.
OdometryResult run_odometry(const io::Sequence& sequence, const Matcher& matcher,
                            const OdometryOptions& options,
                            const std::vector<const PairStage*>& stages = {},
                            std::optional<SequenceStart> start = std::nullopt);

}  // namespace matchloc
