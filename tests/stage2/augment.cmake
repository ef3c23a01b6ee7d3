# stage2/augment: the refiner's training augmentations, checked against exact synthetic geometry.
matchloc_test(test_stage2_augment
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/augment_geometry_test.cc
          ${CMAKE_CURRENT_LIST_DIR}/augment_sample_test.cc
  DEPS matchloc_stage2_augment matchloc_synth opencv_calib3d)
