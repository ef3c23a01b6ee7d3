// Fuzzes the weights reader (io/safetensors.h): the file is checked whole, then every tensor is
// read as what it holds and the others refused.
#include <cstddef>
#include <cstdint>

#include "fuzz_input.h"
#include "io/safetensors.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  const std::string path = matchloc::fuzz::write_input("weights.safetensors", data, size);
  matchloc::fuzz::reject_quietly([&] {
    const matchloc::io::SafetensorsFile file(path);
    for (const std::string& name : file.names()) {
      const matchloc::io::StoredTensor& tensor = file.tensor(name);
      const auto count = static_cast<std::size_t>(tensor.element_count());
      const std::size_t read =
          tensor.is_floating() ? file.read_floats(name).size() : file.read_integers(name).size();
      if (read != count) matchloc::fuzz::broken("a tensor read as another number of values");
      matchloc::fuzz::reject_quietly([&] {
        if (tensor.is_floating()) {
          file.read_integers(name);
        } else {
          file.read_floats(name);
        }
        matchloc::fuzz::broken("a tensor read as the other kind of values");
      });
    }
  });
  return 0;
}
