# MiDaS v2.1 small: the network (midas_net.cc) and the depth estimator MidasDepth (midas.cc).
target_sources(matchloc_deep PRIVATE ${CMAKE_CURRENT_LIST_DIR}/midas_net.cc
                                     ${CMAKE_CURRENT_LIST_DIR}/midas.cc)
