// The per-format sequence readers behind read_sequences and the steps they share. Internal to
// the io layer: other layers call read_sequences (sequence.h).
//
// Each reader lists a source's frames (checking timestamps as it parses, so errors name the
// line), keeps the frames --every/--phase select, attaches ground truth to the kept frames, and
// hands over to finish_sequence for the checks all formats share.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "io/sequence.h"

namespace matchloc::io {

namespace fs = std::filesystem;

// One reader per format (folder_format.cc, kitti_format.cc, tum_format.cc, aisg_format.cc),
// with the layouts and ground-truth rules that read_sequences documents.
Sequence read_folder_format(const fs::path& dir, const ReadOptions& options);
Sequence read_kitti_format(const fs::path& path, const ReadOptions& options);
Sequence read_tum_format(const fs::path& dir, const ReadOptions& options);
std::vector<Sequence> read_aisg_format(const fs::path& file, const ReadOptions& options);
// image_folder_format.cc and video_format.cc.
Sequence read_image_folder(const fs::path& dir, const ReadOptions& options);
Sequence read_video(const fs::path& file, const ReadOptions& options);
// Whether `dir` holds .png/.jpg/.jpeg files, directly or in images/.
bool holds_images(const fs::path& dir);
// Whether `path` is a regular .png/.jpg/.jpeg file (any case).
bool is_image_file(const fs::path& path);

// Format detection asks these too: whether `dir` is a KITTI sequence folder (calib.txt and
// times.txt), and the sequence folders directly under `dir`, sorted.
bool is_kitti_sequence(const fs::path& dir);
std::vector<fs::path> kitti_sequences_in(const fs::path& dir);

// --- steps the readers share (sequence.cc) ---------------------------------------------------

// Parses the timestamp of frame `name` and checks that it comes after `previous`, which it then
// becomes. Timestamps must increase strictly: the pipeline divides by the interval between frames.
double next_stamp(std::string_view text, const std::string& where, const std::string& name,
                  std::optional<double>& previous);

// Throws InputError "missing (purpose)" unless `file` is a regular file.
void require_file(const fs::path& file, const std::string& purpose);

Sequence new_sequence(const fs::path& source, const std::string& id);

// Keeps the frames (and ground truth, when already attached) that --every/--phase select.
void keep_selected(Sequence& sequence, const ReadOptions& options);

// Checks that every kept frame has its image, takes the image size from the first one and
// validates the camera against it (an unknown camera gets its principal point at the centre).
Sequence finish_sequence(Sequence sequence, const std::string& camera_file);

}  // namespace matchloc::io
