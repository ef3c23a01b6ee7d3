// `matchloc run --follow DIR` and `--stdin`: poses on stdout as soon as known, per-frame latency
// on stderr, and every output written at the end of the input or on Ctrl-C.
#include <algorithm>
#include <atomic>
#include <csignal>
#include <iostream>
#include <vector>

#include "cli/commands.h"
#include "core/error.h"
#include "io/trajectory_io.h"
#include "pipeline/live_run.h"

namespace matchloc::cli {
namespace {

std::atomic<bool> g_stop{false};

void request_stop(int) { g_stop = true; }

// Ctrl-C and SIGTERM end the input instead of the process; without SA_RESTART, a read waiting
// on stdin returns at once.
void stop_on_signals() {
  struct sigaction action {};
  action.sa_handler = request_stop;
  sigemptyset(&action.sa_mask);
  action.sa_flags = 0;
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

}  // namespace

void run_live_and_print(const RunRequest& request, const LiveFlags& live) {
  if (!request.refiner_model.empty())
    throw InputError("--refiner", "the refiner does not run live (--follow, --stdin)");
  std::unique_ptr<io::FrameFeed> feed =
      live.follow.empty()
          ? io::read_path_lines(std::cin)
          : io::follow_folder(live.follow, io::FollowOptions{0.02, live.idle_timeout_s});
  stop_on_signals();
  RunRequest told = request;
  told.on_input_note = [quiet = request.quiet](const std::string& line) {
    if (!quiet || line.rfind("warning: ", 0) == 0) std::cerr << line << "\n";
  };
  std::vector<double> latencies;
  const RunSummary summary = run_live(
      told, *feed,
      [&](const LivePose& pose) {
        std::cout << io::tum_line(pose.timestamp, pose.world_from_camera) << std::endl;
        latencies.push_back(pose.latency_ms);
        if (!request.quiet)
          std::cerr << "frame " << pose.index << " " << pose.name << ": " << pose.latency_ms
                    << " ms\n";
      },
      g_stop);
  for (const std::string& warning : summary.warnings) std::cerr << "warning: " << warning << "\n";
  std::sort(latencies.begin(), latencies.end());
  std::cerr << summary.pairs << " pairs; latency per frame median "
            << latencies[latencies.size() / 2] << " ms, max " << latencies.back() << " ms; wrote";
  for (const std::string& path : summary.written) std::cerr << " " << path;
  std::cerr << "\n";
}

}  // namespace matchloc::cli
