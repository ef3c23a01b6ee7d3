set(ba_tests ground_plane_test.cc scale_chain_test.cc carried_scale_test.cc)
if(MATCHLOC_WITH_CERES)
  list(APPEND ba_tests bundle_adjustment_test.cc)
endif()
matchloc_test(test_ba SOURCES ${ba_tests} DEPS matchloc_ba)
# The costs' gradients need Ceres itself, whose matrices an instrumented build cannot free
# (bundle_costs_test.cc says why).
if(MATCHLOC_WITH_CERES AND NOT MATCHLOC_SANITIZE)
  matchloc_test(test_ba_costs SOURCES bundle_costs_test.cc DEPS matchloc_core Ceres::ceres)
endif()
