// Test helper: reading the reference tensors of ../shared/refvectors (NumPy .npy, version 1-3,
// C order, little-endian float32/float64/int64/int32).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <vector>

namespace matchloc::testing {

struct NpyArray {
  std::vector<int64_t> shape;
  std::vector<double> values;  // every dtype widened, C order

  int64_t size() const { return static_cast<int64_t>(values.size()); }
  std::vector<float> floats() const { return {values.begin(), values.end()}; }
};

inline NpyArray read_npy(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open");
  const std::vector<char> bytes{std::istreambuf_iterator<char>(in),
                                std::istreambuf_iterator<char>()};
  if (bytes.size() < 10 || std::memcmp(bytes.data(), "\x93NUMPY", 6) != 0)
    throw std::runtime_error(path + ": not a .npy file");
  const int major = bytes[6];
  std::size_t header_length = 0, header_start = 0;
  if (major == 1) {
    header_length =
        static_cast<unsigned char>(bytes[8]) | (static_cast<unsigned char>(bytes[9]) << 8);
    header_start = 10;
  } else {
    uint32_t length;
    std::memcpy(&length, bytes.data() + 8, 4);
    header_length = length;
    header_start = 12;
  }
  const std::string header(bytes.data() + header_start, header_length);
  if (header.find("'fortran_order': False") == std::string::npos)
    throw std::runtime_error(path + ": only C-order arrays are read");
  const auto descr_at = header.find("'descr': '") + 10;
  const std::string descr = header.substr(descr_at, header.find('\'', descr_at) - descr_at);

  NpyArray array;
  const auto open = header.find('(', header.find("'shape'"));
  const auto close = header.find(')', open);
  const std::string dims = header.substr(open + 1, close - open - 1);
  int64_t count = 1;
  for (std::size_t at = 0; at < dims.size();) {
    const auto comma = dims.find(',', at);
    const std::string token =
        dims.substr(at, comma == std::string::npos ? std::string::npos : comma - at);
    if (token.find_first_of("0123456789") != std::string::npos) {
      array.shape.push_back(std::stoll(token));
      count *= array.shape.back();
    }
    if (comma == std::string::npos) break;
    at = comma + 1;
  }
  const char* data = bytes.data() + header_start + header_length;
  const std::size_t available = bytes.size() - header_start - header_length;
  array.values.resize(static_cast<std::size_t>(count));
  auto widen = [&](auto sample) {
    using T = decltype(sample);
    if (available < array.values.size() * sizeof(T)) throw std::runtime_error(path + ": truncated");
    for (std::size_t i = 0; i < array.values.size(); ++i) {
      T value;
      std::memcpy(&value, data + i * sizeof(T), sizeof(T));
      array.values[i] = static_cast<double>(value);
    }
  };
  if (descr == "<f4")
    widen(float{});
  else if (descr == "<f8")
    widen(double{});
  else if (descr == "<i8")
    widen(int64_t{});
  else if (descr == "<i4")
    widen(int32_t{});
  else
    throw std::runtime_error(path + ": unsupported dtype " + descr);
  return array;
}

// The largest |a - b| over two equally long sequences (infinity when the lengths differ).
template <typename A, typename B>
double max_abs_difference(const A& a, const B& b) {
  if (a.size() != b.size()) return 1e300;
  double worst = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const double d = std::abs(static_cast<double>(a[i]) - static_cast<double>(b[i]));
    if (std::isnan(d)) return 1e300;
    worst = std::max(worst, d);
  }
  return worst;
}

}  // namespace matchloc::testing
