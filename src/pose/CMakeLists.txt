matchloc_library(matchloc_pose
  SOURCES two_view.cc heuristics.cc relative_pose_polish.cc pure_rotation.cc triangulation.cc
  DEPS matchloc_matching opencv_calib3d)
# Eigen's expression templates run about 30 times slower unoptimised; the polish is optimised
# in every build so that Debug and sanitizer test runs stay fast.
set_source_files_properties(relative_pose_polish.cc PROPERTIES COMPILE_OPTIONS -O2)
