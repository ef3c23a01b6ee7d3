// io: the EXIF tags a plain folder of camera images needs when it has no frames.csv or
// camera.json: when each photo was taken and its 35 mm equivalent focal length (libexif).
#pragma once

#include <optional>
#include <string>

namespace matchloc::io {

struct ExifInfo {
  // DateTimeOriginal ("YYYY:MM:DD HH:MM:SS", the camera's local time, read as if UTC: only the
  // intervals between frames matter) plus SubSecTimeOriginal as the fraction, in seconds.
  std::optional<double> time_s;
  std::optional<double> focal_35mm;  // FocalLengthIn35mmFilm, mm
};

// The tags of an image file; empty when it has no EXIF block or lacks them (PNG has none), so
// that a caller can fall back to the next source. Never throws for a malformed block: libexif
// skips what it cannot parse.
ExifInfo read_exif(const std::string& path);

// "YYYY:MM:DD HH:MM:SS" (EXIF's form) and a SubSecTime ("" or digits, the decimal fraction) as
// seconds since 1970 UTC; none when either is malformed or the date is all blanks/zeros (EXIF's
// "unknown").
std::optional<double> exif_time_seconds(const std::string& date_time, const std::string& subsec);

// The focal length in pixels a 35 mm equivalent focal length gives for a width x height image.
// The equivalent is defined on the diagonal (the crop factor is diagonal / 43.27 mm, the 36 x
// 24 mm frame's), so f_px = f35 * diagonal_px / 43.27; for a 3:2 image this is f35 / 36 * width.
double focal_px_from_35mm(double focal_35mm, int width, int height);

}  // namespace matchloc::io
