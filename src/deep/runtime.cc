#include "deep/runtime.h"

#include <torch/torch.h>
#include <unistd.h>

#include <cstdlib>

#include "core/error.h"

namespace matchloc::deep {

void set_torch_threads(int threads) {
  torch::set_num_threads(threads);
  static const bool interop_set = [] {
    try {
      torch::set_num_interop_threads(1);  // allowed once, before any inter-op work has started
      return true;
    } catch (const c10::Error&) {
      return false;
    }
  }();
  (void)interop_set;
}

void reexec_with_passive_openmp_wait(char** argv) {
  if (std::getenv("OMP_WAIT_POLICY") != nullptr) return;
  ::setenv("OMP_WAIT_POLICY", "PASSIVE", 1);
  ::execv("/proc/self/exe", argv);
  // Still here: /proc is unavailable; run on with libgomp's default policy.
}

void check_device(const std::string& device, const std::string& where) {
  if (device == "cpu") return;
  if (device == "cuda") {
    if (!torch::cuda::is_available())
      throw InputError(where,
                       "device 'cuda' is not available (this LibTorch has no CUDA, or no "
                       "GPU is visible); use --device cpu");
    return;
  }
  throw InputError(where, "unknown device '" + device + "' (known: cpu, cuda)");
}

}  // namespace matchloc::deep
