// EXIF through libexif: DateTimeOriginal, SubSecTimeOriginal and FocalLengthIn35mmFilm.
#include "io/exif.h"

#include <libexif/exif-data.h>

#include <cctype>
#include <cmath>
#include <ctime>
#include <memory>

namespace matchloc::io {
namespace {

struct ExifDataFree {
  void operator()(ExifData* data) const { exif_data_unref(data); }
};

// The value of an ASCII tag of the Exif sub-IFD, trailing NULs and blanks dropped.
std::string ascii_tag(ExifData* data, ExifTag tag) {
  ExifEntry* entry = exif_content_get_entry(data->ifd[EXIF_IFD_EXIF], tag);
  if (entry == nullptr || entry->format != EXIF_FORMAT_ASCII || entry->data == nullptr) return "";
  std::string text(reinterpret_cast<const char*>(entry->data), entry->size);
  while (!text.empty() && (text.back() == '\0' || text.back() == ' ')) text.pop_back();
  return text;
}

bool all_digits(const std::string& text) {
  for (char c : text)
    if (!std::isdigit(static_cast<unsigned char>(c))) return false;
  return true;
}

}  // namespace

std::optional<double> exif_time_seconds(const std::string& date_time, const std::string& subsec) {
  // "YYYY:MM:DD HH:MM:SS": digits at fixed places, ':' and ' ' between them.
  if (date_time.size() != 19) return std::nullopt;
  for (std::size_t i = 0; i < date_time.size(); ++i) {
    const char expected = i == 10 ? ' ' : (i == 4 || i == 7 || i == 13 || i == 16) ? ':' : '0';
    const char c = date_time[i];
    if (expected == '0' ? !std::isdigit(static_cast<unsigned char>(c)) : c != expected) {
      return std::nullopt;
    }
  }
  if (!all_digits(subsec)) return std::nullopt;
  std::tm tm{};
  tm.tm_year = std::stoi(date_time.substr(0, 4)) - 1900;
  tm.tm_mon = std::stoi(date_time.substr(5, 2)) - 1;
  tm.tm_mday = std::stoi(date_time.substr(8, 2));
  tm.tm_hour = std::stoi(date_time.substr(11, 2));
  tm.tm_min = std::stoi(date_time.substr(14, 2));
  tm.tm_sec = std::stoi(date_time.substr(17, 2));
  if (tm.tm_year < 0 || tm.tm_mon < 0 || tm.tm_mon > 11 || tm.tm_mday < 1 || tm.tm_mday > 31 ||
      tm.tm_hour > 23 || tm.tm_min > 59 || tm.tm_sec > 60) {
    return std::nullopt;  // also "0000:00:00 00:00:00", EXIF's unknown date
  }
  const double seconds = static_cast<double>(timegm(&tm));
  double fraction = 0, unit = 1;  // digit by digit: std::stod would read the locale's point
  for (char c : subsec) {
    unit /= 10;
    fraction += (c - '0') * unit;
  }
  return seconds + fraction;
}

double focal_px_from_35mm(double focal_35mm, int width, int height) {
  const double frame_diagonal_mm = std::hypot(36.0, 24.0);
  return focal_35mm * std::hypot(width, height) / frame_diagonal_mm;
}

ExifInfo read_exif(const std::string& path) {
  ExifInfo info;
  const std::unique_ptr<ExifData, ExifDataFree> data(exif_data_new_from_file(path.c_str()));
  if (!data) return info;
  info.time_s = exif_time_seconds(ascii_tag(data.get(), EXIF_TAG_DATE_TIME_ORIGINAL),
                                  ascii_tag(data.get(), EXIF_TAG_SUB_SEC_TIME_ORIGINAL));
  ExifEntry* focal =
      exif_content_get_entry(data->ifd[EXIF_IFD_EXIF], EXIF_TAG_FOCAL_LENGTH_IN_35MM_FILM);
  if (focal != nullptr && focal->format == EXIF_FORMAT_SHORT && focal->size >= 2) {
    const ExifShort value = exif_get_short(focal->data, exif_data_get_byte_order(data.get()));
    if (value > 0) info.focal_35mm = value;  // 0 means unknown
  }
  return info;
}

}  // namespace matchloc::io
