matchloc_test(test_ba
  SOURCES ground_plane_test.cc scale_chain_test.cc carried_scale_test.cc
  DEPS matchloc_ba)
