# stage2/inputs: the refiner's per-pair inputs (images, depths, flow, dt, stage-1 pose) computed
# once from stage 1 and cached on disk (OpenCV, Eigen and nlohmann-json; no LibTorch).
matchloc_library(matchloc_stage2_inputs
  SOURCES pair_inputs.cc cache.cc
  DEPS matchloc_depth matchloc_pipeline matchloc_matchers matchloc_stage2_augment opencv_video
       nlohmann_json::nlohmann_json)
