# stage2/train: the training loop of the learned refiner (LibTorch): samples to tensors, the
# trainer with checkpoints / resume / curves, ensembles and inference.
if(NOT MATCHLOC_WITH_TORCH)
  return()
endif()

matchloc_library(matchloc_stage2_train
  SOURCES sample_tensors.cc trainer.cc ensemble.cc
  DEPS matchloc_stage2_model matchloc_stage2_augment matchloc_core opencv_core opencv_imgproc
       opencv_imgcodecs nlohmann_json::nlohmann_json)
target_link_libraries(matchloc_stage2_train PUBLIC torch)

# The refiner's entry point of libmatchloc_learned.so (matchers/CMakeLists.txt).
target_sources(matchloc_learned PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/learned_refiner.cc)
# Headers only of stage2/refine (its structs): linking it would tie the library to the pipeline.
target_link_libraries(matchloc_learned PRIVATE matchloc_stage2_train)
