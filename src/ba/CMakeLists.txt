# ba: multi-frame geometry after the two-view estimate: metric scale from the ground plane,
# scale carried over three views (Eigen and OpenCV), tracks, and the bundle adjustment of a
# window of frames (Ceres, optional: bundle_adjustment.h is a plain header).
if(MATCHLOC_WITH_CERES)
  set(bundle_adjustment_source bundle_adjustment.cc)
else()
  set(bundle_adjustment_source bundle_adjustment_unavailable.cc)
endif()
matchloc_library(matchloc_ba
  SOURCES ground_plane.cc carried_scale.cc scale_chain.cc tracks.cc ${bundle_adjustment_source}
  DEPS matchloc_pose)
if(MATCHLOC_WITH_CERES)
  target_link_libraries(matchloc_ba PRIVATE Ceres::ceres)
endif()
