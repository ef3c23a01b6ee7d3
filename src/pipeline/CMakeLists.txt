matchloc_library(matchloc_pipeline
  SOURCES static_mask.cc odometry.cc
  DEPS matchloc_io matchloc_matching matchloc_pose opencv_imgproc)
