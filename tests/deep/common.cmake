matchloc_test(test_deep_common SOURCES ${CMAKE_CURRENT_LIST_DIR}/common_test.cc DEPS matchloc_deep torch)
