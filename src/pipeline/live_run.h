// pipeline: stage 1 on frames as they arrive (`matchloc run --follow DIR`, `--stdin`): each
// frame's pose told as soon as it is known, and at the end of the input (or when stopped) the
// same OUT/ as a batch run of those frames with the same options writes.
#pragma once

#include <atomic>
#include <functional>
#include <string>

#include "core/pose.h"
#include "io/frame_feed.h"
#include "pipeline/run_output.h"

namespace matchloc {

struct LivePose {
  std::size_t index = 0;  // in the trajectory (skipped frames have none)
  std::string name;
  double timestamp = 0;
  Pose world_from_camera;  // as known now: the scale stage may still amend the last few
  double latency_ms = 0;   // from when the feed first saw the frame to its pose
};

// Runs `request` (its matcher, options, OUT/ and output format; its input is the feed) on the
// frames of `feed` until it ends or `stop` is set. The camera: request.read.camera (--camera),
// else camera.json beside the first frame or one folder up. Timestamps: the feed's, else the
// numbers in the file names, else frame k at k / request.read.fps, else the seconds since the
// first frame arrived; a frame whose timestamp does not increase, or that cannot be read, is
// skipped with a warning. Static regions are not detected (they need frames from the whole
// sequence; --mask and --crop still apply). Throws InputError for no camera and for fewer than
// two usable frames.
RunSummary run_live(const RunRequest& request, io::FrameFeed& feed,
                    const std::function<void(const LivePose&)>& on_pose,
                    const std::atomic<bool>& stop);

}  // namespace matchloc
