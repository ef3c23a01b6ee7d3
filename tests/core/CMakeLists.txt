matchloc_test(test_core SOURCES pose_test.cc trajectory_test.cc camera_test.cc DEPS matchloc_core)
