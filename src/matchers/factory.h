// matchers: every matcher and flow estimator by name, the classical ones of matching/ and the
// learned ones of deep/ (LibTorch, loaded at first use), and one call that sets the threads they
// all run on.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "matching/flow.h"
#include "matching/matcher.h"
#include "matching/monocular_depth.h"

namespace matchloc {

struct MatcherOptions {
  // Keypoints per image for sift (default 8000) and orb (default 3000); 0: the default. akaze
  // keeps what its detector threshold gives (about 1500 on KITTI).
  int max_features = 0;
  float ratio = 0.8f;           // Lowe's ratio test: best / second-best distance below this
  bool mutual = true;           // keep only mutual nearest neighbours
  int dense_grid_step = 8;      // dis: sample the flow every N pixels
  float fb_tolerance_px = 1.f;  // dis, raft: forward-backward error giving confidence 0.5

  // Learned matchers (deep/). The weights file (.safetensors, see tools/convert_weights.py);
  // empty: the model's own file under $MATCHLOC_MODELS, else ../shared/models.
  std::string weights;
  std::string device = "cpu";  // "cpu", or "cuda" where LibTorch was built with CUDA
  bool refine = true;          // loftr-coarse: sub-pixel refinement of the 16-pixel cells
  int flow_iterations = 12;    // raft: update iterations
};

// Classical: "sift", "orb", "akaze", "dis". Learned (built with LibTorch, see below):
// "loftr-coarse", "loftr", "xfeat", "xfeat-onnx" (fixed 640x480), "aliked" (= "aliked-t16"),
// "aliked-n16", "raft". Throws InputError for an unknown name (listing the known ones) and for
// missing or wrong weights.
//
// Confidence of a match, 0.5 where a match becomes as likely right as wrong: sparse matchers give
// 1 - 0.5 (d1 / d2) / ratio (d1, d2: distances to the best and second-best descriptor of the
// other image), i.e. 0.5 at the ratio test's limit (Lowe chose 0.8 where the densities of right
// and wrong matches cross) and 1 for a unique match; dis gives 1 / (1 + (e / fb_tolerance_px)^2)
// for a forward-backward error of e pixels.
std::unique_ptr<Matcher> make_matcher(const std::string& name, const MatcherOptions& options = {});
std::vector<std::string> matcher_names();

// "raft" where built with LibTorch. Weights and device come from the same options as the
// matchers'; InputError for an unknown name or unusable weights.
std::unique_ptr<FlowEstimator> make_flow_estimator(const std::string& name,
                                                   const MatcherOptions& options = {});
std::vector<std::string> flow_estimator_names();

// "midas" where built with LibTorch (MiDaS v2.1 small: its official weights converted under
// midas-small/, else the seeded random ones, with a warning). Weights and device as for the
// matchers; InputError for an unknown name or unusable weights.
std::unique_ptr<MonocularDepth> make_monocular_depth(const std::string& name,
                                                     const MatcherOptions& options = {});
std::vector<std::string> monocular_depth_names();
// Whether `name` is a monocular depth model, built here or not (make_monocular_depth then says
// what is missing).
bool is_monocular_depth_model(const std::string& name);

// Sets the worker threads of OpenCV, the BLAS library and LibTorch (see matching/threads.h);
// LibTorch's when its library is opened, if that comes later.
void configure_threads(int threads);

// The learned models and LibTorch live in a shared library, libmatchloc_learned.so, that
// make_matcher and make_flow_estimator open at the first learned name (not before: LibTorch
// takes half a second to load). They set OMP_WAIT_POLICY=PASSIVE first unless it is set, so that
// LibTorch's idle OpenMP workers sleep instead of spinning on a core another thread needs.
// $MATCHLOC_LEARNED_LIB names the file, else it is looked for in ../lib beside the executable,
// then where the build put it; InputError naming the file when it is missing or cannot be opened.
// Whether it has been opened in this process:
bool learned_library_loaded();

}  // namespace matchloc
