// Reading .safetensors weight files (an 8-byte little-endian header length, a JSON header
// {name: {dtype, shape, data_offsets}, "__metadata__": {...}}, then the raw little-endian data),
// the format every learned model of matchloc loads. Plain C++: no LibTorch needed.
//
// Besides plain float files, this reads the compact random-weight files whose floats are stored
// as I8 with a per-tensor power-of-two scale: value = int8 * 2^e, e = __metadata__["exp2.<name>"].
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace matchloc::io {

struct StoredTensor {
  std::string dtype;  // "F32", "F16", "BF16", "F64", "I8", "U8", "I16", "I32", "I64", "BOOL"
  std::vector<int64_t> shape;  // empty for a scalar
  std::size_t begin = 0;       // byte range in the data section
  std::size_t end = 0;
  int exp2 = 0;              // I8 floats: the power-of-two scale from __metadata__
  bool scaled_int8 = false;  // I8 with an exp2 entry: decoded as floats

  int64_t element_count() const;
  // Whether read_floats gives this tensor's values (float dtypes and scaled I8).
  bool is_floating() const;
};

class SafetensorsFile {
 public:
  // Reads and checks the whole file: header length, JSON, every entry's dtype, shape and data
  // range (inside the data section, size = elements * dtype size, no overlap) and, for I8, the
  // exponent. Throws InputError(path, problem) naming the file and the first problem found.
  explicit SafetensorsFile(const std::string& path);

  const std::string& path() const { return path_; }
  // Tensor names in sorted order (the header's JSON object is unordered).
  std::vector<std::string> names() const;
  bool contains(const std::string& name) const { return tensors_.count(name) > 0; }
  // Throws InputError when the file has no tensor of that name.
  const StoredTensor& tensor(const std::string& name) const;
  const std::map<std::string, std::string>& metadata() const { return metadata_; }

  // The values as float32, converted exactly from F32, F16, BF16 and scaled I8 (F64 is rounded).
  // Throws InputError for integer tensors.
  std::vector<float> read_floats(const std::string& name) const;
  // The values of an integer tensor (I8 without exponent, U8, I16, I32, I64, BOOL) as int64.
  std::vector<int64_t> read_integers(const std::string& name) const;

 private:
  const unsigned char* data(const StoredTensor& tensor) const;

  std::string path_;
  std::vector<unsigned char> bytes_;  // the whole file
  std::size_t data_start_ = 0;
  std::map<std::string, StoredTensor> tensors_;
  std::map<std::string, std::string> metadata_;
};

}  // namespace matchloc::io
