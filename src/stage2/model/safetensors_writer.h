// Writing .safetensors files (the format io/safetensors.h reads): the refiner's weights are saved
// this way. Plain C++; the data is written as given (little-endian, as on the machines matchloc
// runs on).
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace matchloc::stage2 {

struct TensorToWrite {
  std::string name;
  std::string dtype;           // "F32", "I64", ... (io::StoredTensor's names)
  std::vector<int64_t> shape;  // empty for a scalar
  std::vector<unsigned char> bytes;
};

// Writes the tensors in the given order after a JSON header padded to 8 bytes. InputError when
// the file cannot be written or names repeat.
void write_safetensors(const std::string& path, const std::vector<TensorToWrite>& tensors,
                       const std::map<std::string, std::string>& metadata);

}  // namespace matchloc::stage2
