// Process-wide memory tuning for programs that match frame after frame.
#pragma once

namespace matchloc {

// glibc returns large freed blocks to the system at once, so the tens of megabytes of image
// pyramids that SIFT (and DIS) allocate per frame are page-faulted in anew for every frame:
// about half of SIFT's time on KITTI. Call once at program start to keep freed memory for
// reuse instead; it does nothing with other C libraries. Returns whether it took effect.
bool keep_freed_memory_for_reuse();

}  // namespace matchloc
