# stage2/refine: the refiner in the pipeline (with a stand-in model), presets, refiner.json.
matchloc_test(test_stage2_refine
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/refine_test.cc
  DEPS matchloc_stage2_refine matchloc_matchers matchloc_synth)
