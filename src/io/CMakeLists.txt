matchloc_library(matchloc_io
  SOURCES text.cc trajectory_io.cc sequence.cc folder_format.cc kitti_format.cc tum_format.cc
          aisg_format.cc camera_json.cc image.cc safetensors.cc sha256.cc
  DEPS matchloc_core opencv_core opencv_imgcodecs nlohmann_json::nlohmann_json)
target_link_libraries(matchloc_io PRIVATE OpenSSL::Crypto)
