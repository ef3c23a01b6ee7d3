#include "io/safetensors.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <nlohmann/json.hpp>

#include "core/error.h"

namespace matchloc::io {
namespace {

std::size_t dtype_size(const std::string& dtype) {
  static const std::map<std::string, std::size_t> sizes = {
      {"F64", 8}, {"F32", 4}, {"F16", 2}, {"BF16", 2}, {"I64", 8},
      {"I32", 4}, {"I16", 2}, {"I8", 1},  {"U8", 1},   {"BOOL", 1}};
  const auto it = sizes.find(dtype);
  return it == sizes.end() ? 0 : it->second;
}

template <typename T>
T load(const unsigned char* at) {
  T value;
  std::memcpy(&value, at, sizeof(T));  // the format is little-endian, as is every target we build
  return value;
}

float half_to_float(uint16_t half) {
  const int exponent = (half >> 10) & 0x1f;
  const int mantissa = half & 0x3ff;
  const float sign = (half & 0x8000) ? -1.f : 1.f;
  if (exponent == 0) return sign * std::ldexp(static_cast<float>(mantissa), -24);
  if (exponent == 31)
    return mantissa ? std::numeric_limits<float>::quiet_NaN()
                    : sign * std::numeric_limits<float>::infinity();
  return sign * std::ldexp(static_cast<float>(mantissa | 0x400), exponent - 25);
}

float bfloat_to_float(uint16_t bits) {
  const uint32_t wide = static_cast<uint32_t>(bits) << 16;
  float value;
  std::memcpy(&value, &wide, sizeof(value));
  return value;
}

int parse_exponent(const std::string& text, const std::string& path, const std::string& name) {
  std::size_t used = 0;
  int value = 0;
  try {
    value = std::stoi(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || text.empty() || value < -149 || value > 127)
    throw InputError(path, "tensor '" + name + "': exponent '" + text +
                               "' is not an integer power of two scale");
  return value;
}

}  // namespace

int64_t StoredTensor::element_count() const {
  int64_t count = 1;
  for (int64_t extent : shape) count *= extent;
  return count;
}

bool StoredTensor::is_floating() const {
  return dtype == "F32" || dtype == "F64" || dtype == "F16" || dtype == "BF16" || scaled_int8;
}

SafetensorsFile::SafetensorsFile(const std::string& path) : path_(path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot open the weights file");
  bytes_.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  if (bytes_.size() < 8) throw InputError(path, "too short for a safetensors file");
  const uint64_t header_size = load<uint64_t>(bytes_.data());
  if (header_size > bytes_.size() - 8)
    throw InputError(path, "header length " + std::to_string(header_size) +
                               " runs past the end of the file (truncated or not safetensors)");
  data_start_ = 8 + header_size;

  nlohmann::json header;
  try {
    header = nlohmann::json::parse(bytes_.begin() + 8, bytes_.begin() + data_start_);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path, std::string("header is not valid JSON: ") + e.what());
  }
  if (!header.is_object()) throw InputError(path, "header is not a JSON object");

  if (header.contains("__metadata__")) {
    const auto& meta = header["__metadata__"];
    if (!meta.is_object()) throw InputError(path, "__metadata__ is not an object");
    for (const auto& [key, value] : meta.items()) {
      if (!value.is_string()) throw InputError(path, "__metadata__ '" + key + "' is not a string");
      metadata_[key] = value.get<std::string>();
    }
  }

  const std::size_t data_size = bytes_.size() - data_start_;
  std::vector<std::pair<std::size_t, std::size_t>> ranges;
  for (const auto& [name, entry] : header.items()) {
    if (name == "__metadata__") continue;
    const std::string what = "tensor '" + name + "': ";
    if (!entry.is_object() || !entry.contains("dtype") || !entry.contains("shape") ||
        !entry.contains("data_offsets") || !entry["dtype"].is_string() ||
        !entry["shape"].is_array() || !entry["data_offsets"].is_array() ||
        entry["data_offsets"].size() != 2)
      throw InputError(path, what + "needs dtype, shape and two data_offsets");
    StoredTensor tensor;
    tensor.dtype = entry["dtype"].get<std::string>();
    const std::size_t element_size = dtype_size(tensor.dtype);
    if (element_size == 0) throw InputError(path, what + "unsupported dtype " + tensor.dtype);
    for (const auto& offset : entry["data_offsets"])
      if (!offset.is_number_unsigned())
        throw InputError(path, what + "data_offsets are not offsets");
    tensor.begin = entry["data_offsets"][0].get<std::size_t>();
    tensor.end = entry["data_offsets"][1].get<std::size_t>();
    if (tensor.begin > tensor.end || tensor.end > data_size)
      throw InputError(path, what + "data [" + std::to_string(tensor.begin) + ", " +
                                 std::to_string(tensor.end) + ") lies outside the " +
                                 std::to_string(data_size) + " data bytes (truncated file?)");
    // Bounding the nonzero extents' product by the elements of the data range keeps every
    // product of extents (here, element_count, the readers' sizes) from overflowing.
    const std::size_t range_elements = (tensor.end - tensor.begin) / element_size;
    std::size_t nonzero_count = 1;
    bool empty = false;
    for (const auto& extent : entry["shape"]) {
      if (!extent.is_number_unsigned()) throw InputError(path, what + "shape has a bad extent");
      const auto value = extent.get<std::uint64_t>();
      if (value != 0 && value > range_elements / nonzero_count)
        throw InputError(path, what + "data size does not match its shape " +
                                   entry["shape"].dump() + " and dtype");
      if (value != 0) nonzero_count *= value;
      empty = empty || value == 0;
      tensor.shape.push_back(static_cast<int64_t>(value));
    }
    if (tensor.end - tensor.begin != (empty ? 0 : nonzero_count) * element_size)
      throw InputError(path, what + "data size does not match its shape and dtype");
    if (tensor.dtype == "I8") {
      const auto exponent = metadata_.find("exp2." + name);
      if (exponent != metadata_.end()) {
        tensor.exp2 = parse_exponent(exponent->second, path, name);
        tensor.scaled_int8 = true;
      }
    }
    ranges.emplace_back(tensor.begin, tensor.end);
    tensors_.emplace(name, std::move(tensor));
  }
  std::sort(ranges.begin(), ranges.end());
  for (std::size_t i = 1; i < ranges.size(); ++i)
    if (ranges[i].first < ranges[i - 1].second)
      throw InputError(path, "two tensors share data bytes (corrupt header)");
}

std::vector<std::string> SafetensorsFile::names() const {
  std::vector<std::string> names;
  for (const auto& entry : tensors_) names.push_back(entry.first);
  return names;
}

const StoredTensor& SafetensorsFile::tensor(const std::string& name) const {
  const auto it = tensors_.find(name);
  if (it == tensors_.end()) throw InputError(path_, "has no tensor '" + name + "'");
  return it->second;
}

const unsigned char* SafetensorsFile::data(const StoredTensor& tensor) const {
  return bytes_.data() + data_start_ + tensor.begin;
}

std::vector<float> SafetensorsFile::read_floats(const std::string& name) const {
  const StoredTensor& stored = tensor(name);
  if (!stored.is_floating())
    throw InputError(path_, "tensor '" + name + "' holds " + stored.dtype + ", not floats");
  const auto count = static_cast<std::size_t>(stored.element_count());
  const unsigned char* at = data(stored);
  std::vector<float> values(count);
  if (stored.dtype == "F32") {
    std::memcpy(values.data(), at, count * sizeof(float));
  } else if (stored.dtype == "F64") {
    for (std::size_t i = 0; i < count; ++i)
      values[i] = static_cast<float>(load<double>(at + 8 * i));
  } else if (stored.dtype == "F16") {
    for (std::size_t i = 0; i < count; ++i) values[i] = half_to_float(load<uint16_t>(at + 2 * i));
  } else if (stored.dtype == "BF16") {
    for (std::size_t i = 0; i < count; ++i) values[i] = bfloat_to_float(load<uint16_t>(at + 2 * i));
  } else {  // scaled I8: exact, a power of two times a small integer
    const float scale = std::ldexp(1.f, stored.exp2);
    for (std::size_t i = 0; i < count; ++i)
      values[i] = static_cast<float>(static_cast<int8_t>(at[i])) * scale;
  }
  return values;
}

std::vector<int64_t> SafetensorsFile::read_integers(const std::string& name) const {
  const StoredTensor& stored = tensor(name);
  if (stored.is_floating())
    throw InputError(path_, "tensor '" + name + "' holds floats, not integers");
  const auto count = static_cast<std::size_t>(stored.element_count());
  const unsigned char* at = data(stored);
  std::vector<int64_t> values(count);
  for (std::size_t i = 0; i < count; ++i) {
    if (stored.dtype == "I64")
      values[i] = load<int64_t>(at + 8 * i);
    else if (stored.dtype == "I32")
      values[i] = load<int32_t>(at + 4 * i);
    else if (stored.dtype == "I16")
      values[i] = load<int16_t>(at + 2 * i);
    else if (stored.dtype == "I8")
      values[i] = static_cast<int8_t>(at[i]);
    else
      values[i] = at[i];  // U8, BOOL
  }
  return values;
}

}  // namespace matchloc::io
