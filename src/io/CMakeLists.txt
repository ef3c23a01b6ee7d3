matchloc_library(matchloc_io
  SOURCES text.cc trajectory_io.cc sequence.cc camera_json.cc image.cc
  DEPS matchloc_core opencv_core opencv_imgcodecs nlohmann_json::nlohmann_json)
