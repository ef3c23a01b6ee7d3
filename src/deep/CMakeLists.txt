# The learned matchers and optical flow. LibTorch stays inside this library's .cc files and the
# internal headers they share (weights.h, layers.h, tensor_image.h); the public headers
# (runtime.h and one per model family) are plain C++.
if(NOT MATCHLOC_WITH_TORCH)
  return()
endif()

matchloc_library(matchloc_deep
  SOURCES runtime.cc weights.cc layers.cc tensor_image.cc keypoint_features.cc
  DEPS matchloc_matching matchloc_io)
target_link_libraries(matchloc_deep PRIVATE torch)

# Each model family adds its sources (a separate file, so that they can be developed apart).
foreach(family loftr xfeat aliked raft midas)
  include(${CMAKE_CURRENT_SOURCE_DIR}/${family}/sources.cmake OPTIONAL)
endforeach()
