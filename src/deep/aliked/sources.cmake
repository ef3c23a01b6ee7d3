target_sources(matchloc_deep PRIVATE ${CMAKE_CURRENT_LIST_DIR}/aliked_net.cc
                                     ${CMAKE_CURRENT_LIST_DIR}/aliked_matcher.cc)
