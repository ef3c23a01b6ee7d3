// Test helpers: where ../shared is, and skipping with one line when it is absent.
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <unistd.h>

namespace matchloc::testing {

// The shared data folder: $MATCHLOC_SHARED when set, else the one beside the checkout.
inline std::filesystem::path shared_dir() {
  if (const char* env = std::getenv("MATCHLOC_SHARED")) return env;
  return MATCHLOC_SHARED_DIR;
}

inline std::filesystem::path shared_path(const std::string& relative) {
  return shared_dir() / relative;
}

// A fresh, empty temporary folder for one test. ctest runs each test in its own process, several
// at a time, so the process id keeps tests that share a name apart.
inline std::filesystem::path temp_dir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("matchloc-test-" + name + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace matchloc::testing

// Skips the current test with one line when a file of ../shared is missing.
#define MATCHLOC_REQUIRE_SHARED(relative)                                                   \
  do {                                                                                      \
    if (!std::filesystem::exists(::matchloc::testing::shared_path(relative)))               \
      GTEST_SKIP() << "skipped: " << ::matchloc::testing::shared_path(relative).string()    \
                   << " is absent";                                                         \
  } while (0)
