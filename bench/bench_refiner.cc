// bench_refiner: forward time of the stage-2 refiner's encoders on one stacked pair (inference,
// no gradient), per encoder, on the CPU threads asked for.
#include <torch/torch.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "bench_main.h"
#include "deep/runtime.h"
#include "stage2/model/refiner_network.h"

int main(int argc, char** argv) {
  using namespace matchloc;
  deep::reexec_with_passive_openmp_wait(argv);  // before any LibTorch thread spins
  int threads = 2, runs = 10, channels = 9, height = 128, width = 416;
  std::vector<std::string> encoders = {"resnet18", "resnet34", "efficientnet-b0"};
  CLI::App app{"Forward time of the refiner's encoders"};
  app.add_option("--threads", threads, "LibTorch intra-op threads")->capture_default_str();
  app.add_option("--runs", runs, "timed forwards per encoder (after one warm-up)")
      ->check(CLI::PositiveNumber);
  app.add_option("--encoders", encoders, "encoders")->delimiter(',');
  app.add_option("--channels", channels, "input channels")->capture_default_str();
  app.add_option("--width", width, "input width (the quick preset: 208)")->capture_default_str();
  app.add_option("--height", height, "input height (the quick preset: 64)")->capture_default_str();
  return bench::run_main("bench_refiner", app, argc, argv, [&] {
    torch::set_num_threads(threads);
    c10::InferenceMode inference;
    const torch::Tensor input = torch::randn({1, channels, height, width});
    std::printf("%d threads, input 1x%dx%dx%d, median of %d forwards\n", threads, channels, height,
                width, runs);
    for (const std::string& name : encoders) {
      stage2::RefinerOptions options;
      options.encoder = name;
      options.in_channels = channels;
      stage2::RefinerNetwork network(options);
      network.eval();
      const torch::Tensor pose = torch::tensor({{0.f, 0.f, 1.f, 1.f, 0.f, 0.f, 0.f}});
      const auto forward = [&] {
        return options.use_stage1_pose ? network.forward(input, pose) : network.forward(input);
      };
      forward();
      std::vector<double> ms;
      for (int run = 0; run < runs; ++run) {
        const auto start = std::chrono::steady_clock::now();
        forward();
        ms.push_back(
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
                .count());
      }
      std::sort(ms.begin(), ms.end());
      std::printf("%-16s %8.1f ms\n", name.c_str(), ms[ms.size() / 2]);
    }
    return 0;
  });
}
