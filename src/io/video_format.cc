// A video file: its sampled frames decoded once (by libmatchloc_video.so, video_decoder.h) into
// a cache folder keyed by the video and the rate, then read like a listed folder.
#include <dlfcn.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <fstream>

#include "core/error.h"
#include "core/module_file.h"
#include "io/readers.h"
#include "io/text.h"
#include "io/video_decoder.h"

namespace matchloc::io {
namespace {

using DecodeVideo = decltype(&matchloc_decode_video);

// $MATCHLOC_VIDEO_LIB, else ../lib/ beside the executable, else where this build put it (the
// tests); opened once, never closed.
DecodeVideo decoder(const fs::path& video) {
  static const DecodeVideo entry = [&video]() {
    const fs::path file =
        find_module_file("MATCHLOC_VIDEO_LIB", MATCHLOC_VIDEO_LIB_NAME,
                         MATCHLOC_VIDEO_LIB_BUILD_PATH, video.string(), "reading a video");
    void* handle = ::dlopen(file.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (handle == nullptr)
      throw InputError(file.string(), std::string("cannot be loaded: ") + ::dlerror());
    const auto function = reinterpret_cast<DecodeVideo>(::dlsym(handle, "matchloc_decode_video"));
    if (function == nullptr)
      throw InputError(file.string(), "has no matchloc_decode_video: not matchloc's");
    return function;
  }();
  return entry;
}

// FNV-1a, 64 bits: a stable name for the cache folder (std::hash may differ between builds).
std::string fnv1a_hex(const std::string& text) {
  std::uint64_t hash = 14695981039346656037ull;
  for (unsigned char c : text) hash = (hash ^ c) * 1099511628211ull;
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(hash));
  return hex;
}

fs::path cache_folder(const fs::path& video, const ReadOptions& options) {
  const fs::path root = options.video_cache_dir.empty()
                            ? fs::temp_directory_path() / "matchloc-video"
                            : fs::path(options.video_cache_dir);
  const fs::path absolute = fs::absolute(video).lexically_normal();
  const auto modified = fs::last_write_time(video).time_since_epoch().count();
  const std::string key = absolute.string() + "|" + std::to_string(fs::file_size(video)) + "|" +
                          std::to_string(modified) + "|" +
                          (options.fps ? format_number(*options.fps) : "all");
  return root / (video.stem().string() + "-" + fnv1a_hex(key));
}

// Decodes into a private folder, then renames it into place: a folder at `dir` is complete.
void decode_into(const fs::path& video, const fs::path& dir, const ReadOptions& options) {
  const fs::path partial = dir.string() + ".partial-" + std::to_string(::getpid());
  std::error_code error;
  fs::remove_all(partial, error);
  fs::create_directories(partial, error);
  if (error)
    throw InputError(partial.string(),
                     "cannot create the video's frame folder: " + error.message());
  char message[512] = "";
  const int status = decoder(video)(video.c_str(), options.fps.value_or(0.0), partial.c_str(),
                                    message, sizeof message);
  if (status != kVideoDecoded && status != kVideoDecodedAtRate) {
    fs::remove_all(partial, error);
    throw InputError(status == kVideoCannotWrite ? partial.string() : video.string(), message);
  }
  std::ofstream(partial / "timestamps.txt")
      << (status == kVideoDecoded ? "container" : message) << '\n';
  fs::rename(partial, dir, error);
  if (error) fs::remove_all(partial, error);  // another process finished first: use its frames
}

}  // namespace

Sequence read_video(const fs::path& video, const ReadOptions& options) {
  require_file(video, "a video file");
  const fs::path dir = cache_folder(video, options);
  if (!fs::is_regular_file(dir / "frames.csv")) decode_into(video, dir, options);

  const fs::path list = dir / "frames.csv";
  const Csv csv = read_csv(list.string());
  Sequence sequence = new_sequence(video, video.stem().string());
  sequence.stamps_from = StampSource::container;
  std::optional<double> previous;
  for (std::size_t r = 0; r < csv.rows.size(); ++r) {
    const std::string& name = csv.fields[r][csv.require_column("filename")];
    const double stamp = next_stamp(csv.fields[r][csv.require_column("timestamp")],
                                    at_line(list.string(), csv.rows[r].number), name, previous);
    sequence.frames.push_back({stamp, (dir / name).string(), name});
  }
  std::ifstream note(dir / "timestamps.txt");
  std::string how;
  std::getline(note, how);
  if (!how.empty() && how != "container") sequence.warnings.push_back(video.string() + ": " + how);
  keep_selected(sequence, options);
  if (options.camera) {
    sequence.camera = *options.camera;
    sequence.camera_from = CameraSource::flag;
  } else {
    sequence.camera_from = CameraSource::unknown;
  }
  return finish_sequence(std::move(sequence), options.camera ? "--camera" : video.string());
}

}  // namespace matchloc::io
