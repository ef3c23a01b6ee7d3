# stage2/train: samples to tensors, the training loop (determinism, resume, curves), ensembles.
if(NOT MATCHLOC_WITH_TORCH)
  return()
endif()
matchloc_test(test_stage2_train
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/train_refiner_test.cc
  DEPS matchloc_stage2_train)
