# stage2/inputs: the refiner's per-pair inputs from stage 1 and their cache, on a synthetic sequence.
matchloc_test(test_stage2_inputs
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/inputs_builder_test.cc
          ${CMAKE_CURRENT_LIST_DIR}/inputs_cache_test.cc
  DEPS matchloc_stage2_inputs matchloc_matchers matchloc_synth)
if(MATCHLOC_WITH_TORCH)
  target_compile_definitions(test_stage2_inputs PRIVATE MATCHLOC_WITH_TORCH)  # flow "raft"
endif()
