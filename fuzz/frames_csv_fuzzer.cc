// Fuzzes the generic folder's frames.csv (io/folder_format.cc through read_sequences), with a
// valid camera.json beside it and no images. After two bytes of --every/--phase/--frames, the
// bytes up to the first NUL are frames.csv and those after it, if any, groundtruth.txt (TUM).
#include <cstddef>
#include <cstdint>

#include "io/sequence.h"
#include "sequence_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  matchloc::fuzz::write_camera("folder/camera.json", false);
  matchloc::fuzz::read_parts_as(matchloc::io::InputFormat::folder, "folder", data, size,
                                {"folder/frames.csv", "folder/groundtruth.txt"});
  return 0;
}
