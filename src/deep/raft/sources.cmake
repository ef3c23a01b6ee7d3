# RAFT-small: the network (raft_model.cc), its CPU correlation lookup (correlation_lookup.cc)
# and the flow estimator and dense matcher "raft" (raft.cc).
target_sources(matchloc_deep PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/raft_model.cc
  ${CMAKE_CURRENT_LIST_DIR}/correlation_lookup.cc
  ${CMAKE_CURRENT_LIST_DIR}/raft.cc)
# The lookup runs 12 times a flow in every test: optimised in every build type (sanitizers still
# instrument it), as synth is.
set_source_files_properties(${CMAKE_CURRENT_LIST_DIR}/correlation_lookup.cc
  PROPERTIES COMPILE_OPTIONS -O3)
