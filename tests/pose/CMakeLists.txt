matchloc_test(test_pose
  SOURCES two_view_test.cc confidence_order_test.cc heuristics_test.cc no_overlap_rules_test.cc
          relative_pose_polish_test.cc planar_motion_test.cc planar_seed_test.cc
          kitti_pair_test.cc focal_estimation_test.cc synthetic_views.cc
  DEPS matchloc_pose matchloc_matchers opencv_imgcodecs)
