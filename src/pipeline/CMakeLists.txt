# Static-region detection stands alone so that it can be tested and reused without the frame loop.
matchloc_library(matchloc_static_mask
  SOURCES static_mask.cc
  DEPS matchloc_core opencv_core opencv_imgproc)

matchloc_library(matchloc_pipeline
  SOURCES window.cc scale_stage.cc bundle_stage.cc calibration.cc odometry.cc progress.cc run_output.cc run_config.cc
          camera_estimation.cc live_run.cc match_images.cc
  DEPS matchloc_static_mask matchloc_io matchloc_matchers matchloc_pose matchloc_ba matchloc_eval)
