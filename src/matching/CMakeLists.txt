matchloc_library(matchloc_matching
  SOURCES sparse_matcher.cc descriptor_matching.cc keypoint_selection.cc
          dis_matcher.cc
          image_checks.cc allocator.cc threads.cc
  DEPS matchloc_core ${CMAKE_DL_LIBS} opencv_core opencv_imgproc opencv_features2d opencv_video)
