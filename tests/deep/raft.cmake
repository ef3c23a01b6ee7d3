matchloc_test(test_deep_raft SOURCES ${CMAKE_CURRENT_LIST_DIR}/raft_test.cc DEPS matchloc_deep torch)
