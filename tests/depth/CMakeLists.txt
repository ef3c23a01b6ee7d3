# depth: triangulated depth and match-densified flow against the synthetic ground truth.
matchloc_test(test_depth SOURCES depth_test.cc
  DEPS matchloc_depth matchloc_matchers matchloc_synth opencv_imgcodecs)
