# depth: triangulated depth and match-densified flow against the synthetic ground truth.
matchloc_test(test_depth SOURCES depth_test.cc
  DEPS matchloc_depth matchloc_matchers matchloc_synth opencv_imgcodecs)
if(MATCHLOC_WITH_TORCH)
  target_compile_definitions(test_depth PRIVATE MATCHLOC_WITH_TORCH)  # the "midas" source
endif()
