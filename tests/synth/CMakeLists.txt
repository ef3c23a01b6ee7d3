matchloc_test(test_synth SOURCES path_test.cc synth_test.cc
  DEPS matchloc_synth matchloc_io opencv_features2d)
