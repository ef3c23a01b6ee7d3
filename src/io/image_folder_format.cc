// A plain folder of images (no frames.csv): natural-order listing, timestamps from --fps, the
// file names or EXIF, intrinsics from --camera, camera.json or EXIF.
#include <algorithm>
#include <cctype>

#include "core/error.h"
#include "io/exif.h"
#include "io/image.h"
#include "io/readers.h"
#include "io/text.h"

namespace matchloc::io {
namespace {

bool is_digit(char c) { return std::isdigit(static_cast<unsigned char>(c)) != 0; }

std::vector<fs::path> images_directly_in(const fs::path& dir) {
  std::vector<fs::path> images;
  std::error_code ec;
  for (const fs::directory_entry& entry : fs::directory_iterator(dir, ec)) {
    if (is_image_file(entry.path())) images.push_back(entry.path());
  }
  std::sort(images.begin(), images.end(), [](const fs::path& a, const fs::path& b) {
    return natural_less(a.filename().string(), b.filename().string());
  });
  return images;
}

// Timestamps for every image from one source, or why that source cannot give them all
// strictly increasing (so that the next one is tried and the final error can say why each
// failed).
struct Stamps {
  std::vector<double> values;
  std::string failure;  // empty when values holds one per image
};

Stamps check_increasing(Stamps stamps, const std::vector<fs::path>& images) {
  for (std::size_t k = 1; k < stamps.values.size(); ++k) {
    if (stamps.values[k] <= stamps.values[k - 1]) {
      stamps.failure =
          images[k].filename().string() + " is not after " + images[k - 1].filename().string();
      stamps.values.clear();
      break;
    }
  }
  return stamps;
}

Stamps stamps_from_names(const std::vector<fs::path>& images) {
  Stamps stamps;
  for (const fs::path& image : images) {
    const std::optional<double> stamp = stamp_from_file_name(image.filename().string());
    if (!stamp) return {{}, image.filename().string() + " holds no number"};
    stamps.values.push_back(*stamp);
  }
  return check_increasing(std::move(stamps), images);
}

Stamps stamps_from_exif(const std::vector<fs::path>& images) {
  Stamps stamps;
  for (const fs::path& image : images) {
    const std::optional<double> stamp = read_exif(image.string()).time_s;
    if (!stamp) return {{}, image.filename().string() + " has no EXIF DateTimeOriginal"};
    stamps.values.push_back(*stamp);
  }
  return check_increasing(std::move(stamps), images);
}

// The first source of preference (--fps, file names, EXIF) that gives every image a timestamp.
std::vector<double> timestamps(const fs::path& dir, const std::vector<fs::path>& images,
                               const ReadOptions& options, StampSource& source) {
  if (options.fps) {
    source = StampSource::fps;
    std::vector<double> values;
    for (std::size_t k = 0; k < images.size(); ++k) values.push_back(k / *options.fps);
    return values;
  }
  const Stamps names = stamps_from_names(images);
  source = StampSource::file_names;
  if (names.failure.empty()) return names.values;
  const Stamps exif = stamps_from_exif(images);
  source = StampSource::exif;
  if (exif.failure.empty()) return exif.values;
  throw InputError(dir.string(), "no timestamps for its images: file names (" + names.failure +
                                     "), EXIF (" + exif.failure + "); pass --fps F");
}

// --camera, else camera.json / intrinsic_parameters.json, else the EXIF 35 mm equivalent focal
// length, else unknown (fx = fy = 0, the principal point at the centre). Returns the camera file
// for messages.
std::string choose_camera(const fs::path& dir, const ReadOptions& options, Sequence& sequence) {
  if (options.camera) {
    sequence.camera = *options.camera;
    sequence.camera_from = CameraSource::flag;
    return "--camera";
  }
  for (const char* name : {"camera.json", "intrinsic_parameters.json"}) {
    if (fs::is_regular_file(dir / name)) {
      sequence.camera = read_camera_json((dir / name).string());
      sequence.camera_from = CameraSource::file;
      return (dir / name).string();
    }
  }
  const std::string& first = sequence.frames.front().image_path;
  const cv::Size size = load_gray(first).size();
  Camera& camera = sequence.camera;
  camera.cx = (size.width - 1) / 2.0;  // pixel centres at integers, as OpenCV's
  camera.cy = (size.height - 1) / 2.0;
  const std::optional<double> focal_35mm = read_exif(first).focal_35mm;
  if (!focal_35mm) {
    sequence.camera_from = CameraSource::unknown;
    return dir.string();
  }
  camera.fx = camera.fy = focal_px_from_35mm(*focal_35mm, size.width, size.height);
  sequence.camera_from = CameraSource::exif;
  sequence.warnings.push_back(first + ": focal length " + format_number(camera.fx) +
                              " px from EXIF FocalLengthIn35mmFilm " + format_number(*focal_35mm) +
                              " mm, principal point at the centre, no distortion (give " +
                              "camera.json or --camera for a calibrated one)");
  return first;
}

}  // namespace

bool is_image_file(const fs::path& path) {
  const std::string ext = lower(path.extension().string());
  std::error_code ec;
  return (ext == ".png" || ext == ".jpg" || ext == ".jpeg") && fs::is_regular_file(path, ec);
}

bool holds_images(const fs::path& dir) {
  return !images_directly_in(dir).empty() ||
         (fs::is_directory(dir / "images") && !images_directly_in(dir / "images").empty());
}

bool natural_less(const std::string& a, const std::string& b) {
  std::size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    if (is_digit(a[i]) && is_digit(b[j])) {
      std::size_t i_end = i, j_end = j;
      while (i_end < a.size() && is_digit(a[i_end])) ++i_end;
      while (j_end < b.size() && is_digit(b[j_end])) ++j_end;
      // By value: drop leading zeros, then the longer run is larger, else compare digits.
      std::size_t i_first = i, j_first = j;
      while (i_first + 1 < i_end && a[i_first] == '0') ++i_first;
      while (j_first + 1 < j_end && b[j_first] == '0') ++j_first;
      const std::string_view x(a.data() + i_first, i_end - i_first);
      const std::string_view y(b.data() + j_first, j_end - j_first);
      if (x.size() != y.size()) return x.size() < y.size();
      if (x != y) return x < y;
      if (i_end - i != j_end - j) return i_end - i < j_end - j;  // "01" after "1"
      i = i_end;
      j = j_end;
      continue;
    }
    if (a[i] != b[j]) return static_cast<unsigned char>(a[i]) < static_cast<unsigned char>(b[j]);
    ++i;
    ++j;
  }
  return a.size() - i < b.size() - j;
}

std::optional<double> stamp_from_file_name(const std::string& file_name) {
  const std::string stem = fs::path(file_name).stem().string();
  // The last run of digits, and the run before it when a single '.' joins them (the fraction).
  std::size_t end = stem.size();
  while (end > 0 && !is_digit(stem[end - 1])) --end;
  if (end == 0) return std::nullopt;
  std::size_t begin = end;
  while (begin > 0 && is_digit(stem[begin - 1])) --begin;
  std::string integer = stem.substr(begin, end - begin), fraction;
  if (begin >= 2 && stem[begin - 1] == '.' && is_digit(stem[begin - 2])) {
    fraction = integer;
    std::size_t int_begin = begin - 1;
    while (int_begin > 0 && is_digit(stem[int_begin - 1])) --int_begin;
    integer = stem.substr(int_begin, begin - 1 - int_begin);
  }
  // 10-19 digits: a Unix time in s, ms, us or ns, told apart by the length (a 10-digit second
  // count covers 2001-2286); the point moves left by the unit's power of ten.
  std::size_t significant = integer.find_first_not_of('0');
  if (significant == std::string::npos) significant = integer.size() - 1;
  const std::size_t digits = integer.size() - significant;
  if (digits >= 10 && digits <= 19) {
    const std::size_t shift = std::min<std::size_t>(3 * ((digits - 10) / 3), 9);
    fraction = integer.substr(integer.size() - shift) + fraction;
    integer.resize(integer.size() - shift);
  }
  const std::string text = fraction.empty() ? integer : integer + "." + fraction;
  return parse_number(text, file_name, "timestamp ");
}

Sequence read_image_folder(const fs::path& dir, const ReadOptions& options) {
  std::vector<fs::path> images = images_directly_in(dir);
  if (images.empty() && fs::is_directory(dir / "images"))
    images = images_directly_in(dir / "images");
  if (images.empty()) {
    throw InputError(dir.string(), "holds no images (.png, .jpg, .jpeg, directly or in images/)");
  }
  Sequence sequence = new_sequence(dir, dir.filename().string());
  const std::vector<double> stamps = timestamps(dir, images, options, sequence.stamps_from);
  for (std::size_t k = 0; k < images.size(); ++k) {
    sequence.frames.push_back({stamps[k], images[k].string(), images[k].filename().string()});
  }
  keep_selected(sequence, options);
  const std::string camera_file = choose_camera(dir, options, sequence);
  return finish_sequence(std::move(sequence), camera_file);
}

}  // namespace matchloc::io
