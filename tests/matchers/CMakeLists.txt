matchloc_test(test_matchers SOURCES factory_test.cc DEPS matchloc_matchers opencv_imgproc)
if(MATCHLOC_WITH_TORCH)
  target_compile_definitions(test_matchers PRIVATE MATCHLOC_WITH_TORCH)
  # Links LibTorch itself only to read back the threads the learned library gave it.
  matchloc_test(test_learned_matchers SOURCES learned_factory_test.cc
    DEPS matchloc_matchers opencv_imgproc torch)
endif()
