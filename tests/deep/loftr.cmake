matchloc_test(test_deep_loftr
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/loftr_reference_test.cc
          ${CMAKE_CURRENT_LIST_DIR}/loftr_matcher_test.cc
  DEPS matchloc_deep torch)
