matchloc_test(test_deep_xfeat SOURCES ${CMAKE_CURRENT_LIST_DIR}/xfeat_test.cc DEPS matchloc_deep torch)
