matchloc_test(test_eval
  SOURCES metrics_test.cc association_test.cc report_test.cc plot_test.cc
          relative_pose_auc_test.cc
  DEPS matchloc_eval)
# Reads evo's trajectories once per binary: keep it apart from the quick unit tests.
matchloc_test(test_eval_evo SOURCES evo_reproduction_test.cc DEPS matchloc_eval)
