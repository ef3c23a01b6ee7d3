# depth: dense depth and flow from what stage 1 measured (triangulated inliers, match
# displacements), the refiner's inputs where no learned model is built (OpenCV and Eigen only).
matchloc_library(matchloc_depth
  SOURCES densify.cc depth_estimator.cc match_flow.cc
  DEPS matchloc_pose matchloc_matchers opencv_core opencv_imgproc opencv_calib3d)
