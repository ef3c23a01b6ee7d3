// What every fuzz target shares: the fuzzer's bytes written to a file of this process's own
// (the readers take paths), and the rule that bad input may only raise InputError.
#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "core/error.h"

namespace matchloc::fuzz {

// A folder under the temporary directory for this process's inputs, made on first use and
// removed at exit.
inline const std::filesystem::path& scratch_dir() {
  static const std::filesystem::path dir = [] {
    const auto made =
        std::filesystem::temp_directory_path() / ("matchloc-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(made);
    std::atexit([] {
      std::error_code ignored;
      std::filesystem::remove_all(scratch_dir(), ignored);
    });
    return made;
  }();
  return dir;
}

// Writes `size` bytes to `relative` under scratch_dir() (replacing it) and returns its path.
inline std::string write_input(const std::string& relative, const uint8_t* data, std::size_t size) {
  const auto path = scratch_dir() / relative;
  std::filesystem::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  if (!out.flush()) std::abort();  // the fuzzer's own disk, not the reader under test
  return path.string();
}

// Runs `read`: an InputError is the answer bad input deserves; anything else escapes, and
// libFuzzer reports it (an uncaught exception aborts) like a crash. With MATCHLOC_FUZZ_VERBOSE
// set, prints the error, to see how far a seed gets.
template <typename Read>
void reject_quietly(Read&& read) {
  static const bool verbose = std::getenv("MATCHLOC_FUZZ_VERBOSE") != nullptr;
  try {
    read();
  } catch (const InputError& e) {
    if (verbose) std::fprintf(stderr, "InputError: %s\n", e.what());
  }
}

// The fuzzer's own check that failed: prints `what` and aborts, so that libFuzzer keeps the input.
[[noreturn]] inline void broken(const char* what) {
  std::fputs(what, stderr);
  std::fputs("\n", stderr);
  std::abort();
}

}  // namespace matchloc::fuzz
