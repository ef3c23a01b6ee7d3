// Test helpers: where ../shared is, and skipping with one line when it is absent (failing
// instead when MATCHLOC_REQUIRE_SHARED=1, as CI sets it: a broken path must not silently skip
// half the suite).
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

namespace matchloc::testing {

// The shared data folder: $MATCHLOC_SHARED when set, else the one beside the checkout.
inline std::filesystem::path shared_dir() {
  if (const char* env = std::getenv("MATCHLOC_SHARED")) return env;
  return MATCHLOC_SHARED_DIR;
}

inline std::filesystem::path shared_path(const std::string& relative) {
  return shared_dir() / relative;
}

// MATCHLOC_REQUIRE_SHARED=1: missing shared data is a failure, not a skip.
inline bool shared_data_required() {
  const char* env = std::getenv("MATCHLOC_REQUIRE_SHARED");
  return env != nullptr && std::string(env) == "1";
}

// The folders temp_dir made, removed when the test program ends with every test passed (a
// training test's is 0.7 GB: a suite that kept them filled /tmp). A failed test's stay for a
// look, and so does every one under MATCHLOC_KEEP_TEST_DIRS=1.
class TempDirs {
 public:
  static TempDirs& instance() {
    static TempDirs dirs;
    return dirs;
  }
  void add(const std::filesystem::path& dir) { dirs_.push_back(dir); }
  ~TempDirs() {
    const char* keep = std::getenv("MATCHLOC_KEEP_TEST_DIRS");
    if ((keep != nullptr && std::string(keep) == "1") || unit_test_->Failed()) return;
    std::error_code ignored;  // a folder a test removed itself is fine
    for (const std::filesystem::path& dir : dirs_) std::filesystem::remove_all(dir, ignored);
  }

 private:
  // Taken first so that GoogleTest's instance outlives this one (statics end in reverse order).
  TempDirs() : unit_test_(::testing::UnitTest::GetInstance()) {}
  ::testing::UnitTest* unit_test_;
  std::vector<std::filesystem::path> dirs_;
};

// A fresh, empty temporary folder for one test. ctest runs each test in its own process, several
// at a time, so the process id keeps tests that share a name apart.
inline std::filesystem::path temp_dir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("matchloc-test-" + name + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  TempDirs::instance().add(dir);
  return dir;
}

}  // namespace matchloc::testing

// Skips the current test with one line when a file of ../shared is missing; fails it instead
// under MATCHLOC_REQUIRE_SHARED=1.
#define MATCHLOC_REQUIRE_SHARED(relative)                                                      \
  do {                                                                                         \
    const auto matchloc_shared_file = ::matchloc::testing::shared_path(relative);              \
    if (!std::filesystem::exists(matchloc_shared_file)) {                                      \
      if (::matchloc::testing::shared_data_required())                                         \
        FAIL() << matchloc_shared_file.string() << " is absent and MATCHLOC_REQUIRE_SHARED=1"; \
      GTEST_SKIP() << "skipped: " << matchloc_shared_file.string() << " is absent";            \
    }                                                                                          \
  } while (0)
