# RAFT-small: the network (raft_model.cc) and the flow estimator and dense matcher "raft" (raft.cc).
target_sources(matchloc_deep PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/raft_model.cc
  ${CMAKE_CURRENT_LIST_DIR}/raft.cc)
