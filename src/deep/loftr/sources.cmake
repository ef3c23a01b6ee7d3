# LoFTR (coarse student and full outdoor model): the network and its matchers.
target_sources(matchloc_deep PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/loftr_net.cc
  ${CMAKE_CURRENT_LIST_DIR}/loftr_matcher.cc
  ${CMAKE_CURRENT_LIST_DIR}/cell_tracking.cc)
