matchloc_library(matchloc_synth
  SOURCES path.cc scene.cc render.cc sequence.cc write.cc
  DEPS matchloc_io opencv_core opencv_imgproc opencv_imgcodecs opencv_video
       nlohmann_json::nlohmann_json)
