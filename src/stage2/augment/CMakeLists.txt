# stage2/augment: training augmentations of the learned refiner (OpenCV and Eigen only).
matchloc_library(matchloc_stage2_augment
  SOURCES pair_sample.cc photometric.cc geometric.cc augment.cc
  DEPS matchloc_core opencv_core opencv_imgproc)
