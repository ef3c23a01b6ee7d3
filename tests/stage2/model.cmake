# stage2/model: the refiner's networks, composition, loss, options and weights files (LibTorch).
if(NOT MATCHLOC_WITH_TORCH)
  return()
endif()
matchloc_test(test_stage2_model
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/model_options_test.cc
          ${CMAKE_CURRENT_LIST_DIR}/model_network_test.cc
          ${CMAKE_CURRENT_LIST_DIR}/model_loss_test.cc
  DEPS matchloc_stage2_model)
