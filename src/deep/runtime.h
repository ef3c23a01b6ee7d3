// deep: the learned matchers (LoFTR, XFeat, ALIKED) and optical flow (RAFT) on LibTorch, with
// weights read from safetensors files. This header is the process-level part: threads and the
// OpenMP wait policy.
#pragma once

#include <string>

namespace matchloc::deep {

// LibTorch's intra-op threads (Debian's build defaults to 1 here); inter-op work stays on one
// thread, as the models run one at a time.
void set_torch_threads(int threads);

// LibTorch's OpenMP (libgomp) spins its idle workers for a while before sleeping; on a machine
// whose other core is busy a spinning worker steals the time the working one needs, and
// inference stalls. libgomp reads OMP_WAIT_POLICY once, when it is loaded. The matchloc program
// does not link LibTorch: it sets the variable before it opens libmatchloc_learned.so
// (matchers/learned_loader.h). A program that links LibTorch itself (the deep tests, the
// benchmarks) calls this first thing in main instead: when the variable is unset it sets it to
// PASSIVE and re-executes the program (same arguments).
// Returns only when the variable was already set or the re-execution failed.
void reexec_with_passive_openmp_wait(char** argv);

// "cpu", or "cuda" when this LibTorch has CUDA and a device; InputError(where, ...) otherwise.
void check_device(const std::string& device, const std::string& where);

}  // namespace matchloc::deep
