# ba: multi-frame geometry after the two-view estimate: metric scale from the ground plane,
# scale carried over three views (Eigen and OpenCV only).
matchloc_library(matchloc_ba
  SOURCES ground_plane.cc carried_scale.cc scale_chain.cc
  DEPS matchloc_pose)
