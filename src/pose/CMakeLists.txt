matchloc_library(matchloc_pose
  SOURCES two_view.cc heuristics.cc relative_pose_polish.cc pure_rotation.cc triangulation.cc
          focal_estimation.cc planar_motion.cc
  DEPS matchloc_matching opencv_calib3d)
# Eigen's expression templates run about 30 times slower unoptimised; the polish, the focal
# estimation (which polishes at every focal length it tries) and the planar-motion RANSAC are
# optimised in every build so that Debug and sanitizer test runs stay fast.
set_source_files_properties(relative_pose_polish.cc focal_estimation.cc planar_motion.cc
                            PROPERTIES COMPILE_OPTIONS -O2)
