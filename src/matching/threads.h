#pragma once

namespace matchloc {

// Sets the worker threads of everything matching runs on: OpenCV's parallel loops and, when the
// process uses OpenBLAS (Debian's libblas alternative with libopenblas0-pthread), the BLAS
// threads of the descriptor-distance GEMM, which cv::setNumThreads does not reach. Returns
// whether a BLAS thread setting was found.
bool set_thread_count(int threads);

}  // namespace matchloc
