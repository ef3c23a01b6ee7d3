// What the sequence readers' fuzz targets share: ReadOptions from the fuzzer's first bytes, the
// rest split into the files of a layout, and a valid camera file beside them, so that reading
// goes on past the camera.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <initializer_list>
#include <string>

#include "fuzz_input.h"
#include "io/sequence.h"

namespace matchloc::fuzz {

// Takes two bytes (fewer when there are fewer): --every 1-4 with a phase below it, and a
// --frames range of small bounds or none.
inline io::ReadOptions read_options(const uint8_t*& data, std::size_t& size) {
  io::ReadOptions options;
  if (size < 2) return options;
  options.every = 1 + data[0] % 4;
  options.phase = (data[0] / 4) % options.every;
  if (data[1] & 0x80) {
    options.frames.first = data[1] & 0x7;
    if (data[1] & 0x40) options.frames.end = options.frames.first + 1 + ((data[1] >> 3) & 0x7);
  }
  data += 2;
  size -= 2;
  return options;
}

// Writes the input's parts between NUL bytes to `files` under scratch_dir(), in order: the last
// one takes the rest, NULs included, and a file whose part is missing (fewer NULs) is removed.
inline void write_parts(const uint8_t* data, std::size_t size,
                        std::initializer_list<const char*> files) {
  const uint8_t* end = data + size;
  const uint8_t* part = data;
  std::size_t index = 0;
  for (const char* file : files) {
    const bool last = ++index == files.size();
    if (part == nullptr) {
      std::filesystem::remove(scratch_dir() / file);
      continue;
    }
    const uint8_t* stop = last ? end : std::find(part, end, 0);
    write_input(file, part, static_cast<std::size_t>(stop - part));
    part = stop == end ? nullptr : stop + 1;
  }
}

// Writes a valid camera file at `relative` under scratch_dir() (the principal point spelt Cx, Cy
// where `challenge`).
inline void write_camera(const std::string& relative, bool challenge) {
  const std::string text = challenge ? R"({"fx": 500, "fy": 500, "Cx": 320, "Cy": 240})"
                                     : R"({"fx": 500, "fy": 500, "cx": 320, "cy": 240})";
  write_input(relative, reinterpret_cast<const uint8_t*>(text.data()), text.size());
}

// Reads `dir` (under scratch_dir()) as `format`, with the options of the input's first two bytes,
// after writing the parts of the rest to `files` (write_parts).
inline void read_parts_as(io::InputFormat format, const std::string& dir, const uint8_t* data,
                          std::size_t size, std::initializer_list<const char*> files) {
  io::ReadOptions options = read_options(data, size);
  options.format = format;
  write_parts(data, size, files);
  reject_quietly([&] { io::read_sequences((scratch_dir() / dir).string(), options); });
}

}  // namespace matchloc::fuzz
