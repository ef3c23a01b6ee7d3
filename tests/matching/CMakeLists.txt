matchloc_test(test_matching
  SOURCES matcher_test.cc descriptor_matching_test.cc keypoint_selection_test.cc threads_test.cc
  DEPS matchloc_matchers opencv_imgproc)
