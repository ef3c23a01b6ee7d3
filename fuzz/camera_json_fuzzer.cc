// Fuzzes camera.json (io/sequence.h read_camera_json). A camera that reads must write back and
// read again unchanged (its size only when both width and height are given: the writer leaves
// out half a size).
#include <cstddef>
#include <cstdint>

#include "fuzz_input.h"
#include "io/sequence.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  const std::string path = matchloc::fuzz::write_input("camera.json", data, size);
  matchloc::fuzz::reject_quietly([&] {
    const matchloc::Camera camera = matchloc::io::read_camera_json(path);
    const std::string copy = (matchloc::fuzz::scratch_dir() / "copy.json").string();
    matchloc::io::write_camera_json(copy, camera);
    const matchloc::Camera again = matchloc::io::read_camera_json(copy);
    if (again.fx != camera.fx || again.fy != camera.fy || again.cx != camera.cx ||
        again.cy != camera.cy || again.dist != camera.dist ||
        (camera.width > 0 && camera.height > 0 &&
         (again.width != camera.width || again.height != camera.height))) {
      matchloc::fuzz::broken("camera.json written back reads as another camera");
    }
  });
  return 0;
}
