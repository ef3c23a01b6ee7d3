matchloc_test(test_deep_midas SOURCES ${CMAKE_CURRENT_LIST_DIR}/midas_test.cc DEPS matchloc_deep torch)
