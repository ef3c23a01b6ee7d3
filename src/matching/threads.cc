#include "matching/threads.h"

#include <dlfcn.h>

#include <opencv2/core/utility.hpp>

namespace matchloc {

bool set_thread_count(int threads) {
  cv::setNumThreads(threads);
  // Looked up at run time: the BLAS behind libblas.so.3 is chosen by Debian's alternatives,
  // not at link time, and the reference BLAS has no threads to set.
  using SetThreads = void (*)(int);
  const auto openblas_set =
      reinterpret_cast<SetThreads>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"));
  if (openblas_set == nullptr) return false;
  openblas_set(threads);
  return true;
}

}  // namespace matchloc
