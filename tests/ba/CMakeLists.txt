set(ba_tests ground_plane_test.cc scale_chain_test.cc carried_scale_test.cc)
if(MATCHLOC_WITH_CERES)
  list(APPEND ba_tests bundle_adjustment_test.cc)  # the costs' gradients need Ceres itself
endif()
matchloc_test(test_ba SOURCES ${ba_tests} DEPS matchloc_ba)
if(MATCHLOC_WITH_CERES)
  target_link_libraries(test_ba PRIVATE Ceres::ceres)
endif()
