matchloc_library(matchloc_core
  SOURCES pose.cc camera.cc trajectory.cc
  DEPS Eigen3::Eigen)
