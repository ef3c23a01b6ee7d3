// io: the entry point of libmatchloc_video.so, the module that decodes videos with OpenCV's
// videoio (FFmpeg). A module because Debian's libopencv_videoio links FFmpeg, GStreamer and
// imgcodecs with GDAL (some 240 libraries): the program opens it at the first video only, so
// that --help, eval and image runs start without them (see cli/lazy_imgcodecs.cc).
#pragma once

#include <cstddef>

extern "C" {

// What matchloc_decode_video reports.
enum MatchlocVideoStatus {
  kVideoDecoded = 0,        // timestamps from the container (CAP_PROP_POS_MSEC)
  kVideoDecodedAtRate = 1,  // the container's times did not increase: frame k at k / its fps
  kVideoCannotOpen = 2,     // `message` says why
  kVideoNoFrames = 3,
  kVideoCannotWrite = 4,
};

// Decodes `video` with OpenCV's FFmpeg backend, keeping every frame (fps <= 0) or, for each
// step t0 + k / fps from the first frame's time t0, the frame whose time is nearest (a frame
// nearest to several steps is kept once). Writes the kept frames as out_dir/NNNNNN.png (NNNNNN
// the frame's index in the video) and out_dir/frames.csv (`filename,timestamp`, seconds, the
// shortest form that reads back exactly). `message` receives a NUL-terminated explanation.
int matchloc_decode_video(const char* video, double fps, const char* out_dir, char* message,
                          std::size_t message_size);
}
