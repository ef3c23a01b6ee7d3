// Fuzzes the challenge CSV as an input (io/aisg_format.cc through read_sequences, its pose
// columns through the trajectory reader), with a valid intrinsic_parameters.json beside it and
// no images. Two bytes of --every/--phase/--frames come first, the rest is the CSV.
#include <cstddef>
#include <cstdint>

#include "io/sequence.h"
#include "sequence_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  matchloc::fuzz::write_camera("aisg/intrinsic_parameters.json", true);
  matchloc::fuzz::read_parts_as(matchloc::io::InputFormat::aisg, "aisg/challenge.csv", data, size,
                                {"aisg/challenge.csv"});
  return 0;
}
