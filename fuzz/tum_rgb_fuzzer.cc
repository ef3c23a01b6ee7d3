// Fuzzes the TUM RGB-D folder (io/tum_format.cc through read_sequences): rgb.txt and its ground
// truth, interpolated at the frames' timestamps, with a valid camera.json beside them and no
// images. After two bytes of --every/--phase/--frames, the bytes up to the first NUL are rgb.txt
// and those after it, if any, groundtruth.txt.
#include <cstddef>
#include <cstdint>

#include "io/sequence.h"
#include "sequence_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  matchloc::fuzz::write_camera("tum/camera.json", false);
  matchloc::fuzz::read_parts_as(matchloc::io::InputFormat::tum, "tum", data, size,
                                {"tum/rgb.txt", "tum/groundtruth.txt"});
  return 0;
}
