// bench: image pairs with ground-truth relative poses, for relative-pose benchmarks: pairs
// i -> i + step of a sequence with ground truth (KITTI, TUM, any format io::read_sequences reads)
// and SuperGlue's pair lists.
#pragma once

#include <cstddef>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/camera.h"
#include "core/pose.h"
#include "io/sequence.h"
#include "matching/matcher.h"

namespace matchloc::bench {

// One image of a pair set.
struct PairImage {
  std::string path;
  // Quarter turns counter-clockwise (np.rot90) that make the image upright before matching:
  // SuperGlue's EXIF rotation. Matches are turned back before the pose is estimated, so the
  // camera and the ground truth stay those of the image as stored.
  int rotation = 0;
  Camera camera;  // of the image as stored
};

struct PosePair {
  std::size_t first = 0, second = 0;  // indices into PairSet::images; second is the newer image
  Pose second_from_first;             // ground truth
  double dt = 1;                      // seconds between the images (1 when the source has none)
};

struct PairSet {
  std::string name;         // kitti, tum, or the pair list's file name
  std::string description;  // one line for reports, after the number of pairs
  std::vector<PairImage> images;
  std::vector<PosePair> pairs;

  // Mean ground-truth translation of the pairs in metres: the constant step that the challenge
  // metric's R_t is computed with (the scale a monocular estimate cannot know).
  double mean_step_m() const;
};

// The pairs i -> i + step (i = 0, 1, ...) of the one sequence at `path`, which must have ground
// truth. Throws InputError naming the path otherwise, or when it has no such pair.
PairSet sequence_pairs(const std::string& name, const std::string& path, io::InputFormat format,
                       int step);

// A pair list in SuperGlue's format, one pair a line: `name0 name1 rot0 rot1 K0 K1 T_0to1` with
// K row-major 3x3 (pinhole, no skew) of the images as stored, T_0to1 row-major 4x4
// (second_from_first) and rot in quarter turns (0-3); names relative to image_dir. Blank lines
// and lines starting with '#' are skipped. Throws InputError naming the file and line for a
// malformed line or a missing image.
PairSet superglue_pairs(const std::string& list, const std::string& image_dir);

// The image as 8-bit gray, turned upright by its rotation; `stored` receives its size as stored.
cv::Mat load_upright(const PairImage& image, cv::Size& stored);

// A point of the image turned by `rotation` quarter turns, back in the image as stored (pixel
// centres at integers, as np.rot90 moves them).
cv::Point2f unrotate(const cv::Point2f& p, int rotation, const cv::Size& stored);

// Matches of the upright images, in the pixels of the first image's camera: each point turned
// back into its image as stored, and the second image's points moved into the first camera by
// K_first K_second^-1 when the two cameras differ (then neither may have distortion).
std::vector<Match> in_first_camera(std::vector<Match> matches, const PairImage& first,
                                   const cv::Size& first_size, const PairImage& second,
                                   const cv::Size& second_size);

}  // namespace matchloc::bench
