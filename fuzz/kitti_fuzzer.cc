// Fuzzes the KITTI odometry layout (io/kitti_format.cc through read_sequences): times.txt,
// calib.txt and the ground truth poses/00.txt, with three empty images 000000.png to 000002.png
// in image_0. After two bytes of --every/--phase/--frames, the parts between NUL bytes are
// times.txt, calib.txt and poses/00.txt (a missing part: no such file).
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_input.h"
#include "io/sequence.h"
#include "sequence_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  for (const char* image : {"000000.png", "000001.png", "000002.png"})
    matchloc::fuzz::write_input(std::string("kitti/sequences/00/image_0/") + image, data, 0);
  matchloc::fuzz::read_parts_as(
      matchloc::io::InputFormat::kitti, "kitti/sequences/00", data, size,
      {"kitti/sequences/00/times.txt", "kitti/sequences/00/calib.txt", "kitti/poses/00.txt"});
  return 0;
}
