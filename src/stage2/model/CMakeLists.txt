# stage2/model: the networks of the learned second-stage pose refiner and their loss (LibTorch).
# Plain C++ (options, quaternion helpers, the safetensors writer) sits beside the torch::nn
# modules of encoders.h / refiner_network.h / pose_loss.h, which training code uses directly.
if(NOT MATCHLOC_WITH_TORCH)
  return()
endif()

matchloc_library(matchloc_stage2_model
  SOURCES refiner_options.cc quaternion.cc safetensors_writer.cc encoders.cc loftr_init.cc
          refiner_network.cc pose_loss.cc
  DEPS matchloc_io matchloc_core nlohmann_json::nlohmann_json)
target_link_libraries(matchloc_stage2_model PUBLIC torch)
