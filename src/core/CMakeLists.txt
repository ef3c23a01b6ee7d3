matchloc_library(matchloc_core
  SOURCES pose.cc camera.cc trajectory.cc module_file.cc
  DEPS Eigen3::Eigen)
