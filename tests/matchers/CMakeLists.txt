if(MATCHLOC_WITH_TORCH)
  matchloc_test(test_learned_matchers SOURCES learned_factory_test.cc DEPS matchloc_matchers opencv_imgproc)
endif()
