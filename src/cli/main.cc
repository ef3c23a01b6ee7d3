#include <cstdlib>
#include <fstream>
#include <iostream>
#include <thread>

#include "cli/commands.h"
#include "core/error.h"
#include "matchers/factory.h"
#include "matching/allocator.h"

namespace {

// For the tests (tests/cli): with MATCHLOC_MAPS_AT_EXIT=FILE the program writes the files it has
// mapped (/proc/self/maps) to FILE when it ends, to check which libraries a command loaded.
void write_maps_at_exit() {
  static const char* file = std::getenv("MATCHLOC_MAPS_AT_EXIT");
  if (file == nullptr || *file == '\0') return;
  std::atexit([] {
    std::ifstream maps("/proc/self/maps");
    std::ofstream(file) << maps.rdbuf();
  });
}

}  // namespace

int main(int argc, char** argv) {
  write_maps_at_exit();
  matchloc::keep_freed_memory_for_reuse();
  CLI::App app{"matchloc: monocular visual odometry from low-frequency video"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "matchloc 0.1.0");
  int threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  app.add_option("--threads", threads, "Worker threads (OpenCV, BLAS and LibTorch)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  matchloc::cli::add_run_command(app);
  matchloc::cli::add_eval_command(app);
  matchloc::cli::add_synth_command(app);
  matchloc::cli::add_calibrate_command(app);
  matchloc::cli::add_demo_command(app);
  matchloc::cli::add_features_command(app);
  matchloc::cli::add_train_command(app);
  // Thread counts are set before any subcommand runs, never left to library defaults.
  app.parse_complete_callback([&threads] { matchloc::configure_threads(threads); });

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  } catch (const matchloc::InputError& e) {
    std::cerr << "matchloc: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "matchloc: internal error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
