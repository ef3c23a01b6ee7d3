matchloc_library(matchloc_eval
  SOURCES statistics.cc alignment.cc metrics.cc association.cc report.cc plot.cc
          relative_pose_auc.cc
  DEPS matchloc_io opencv_imgproc opencv_imgcodecs nlohmann_json::nlohmann_json)
