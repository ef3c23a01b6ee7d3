matchloc_test(test_deep_aliked SOURCES ${CMAKE_CURRENT_LIST_DIR}/aliked_test.cc DEPS matchloc_deep torch)
