# The program links no LibTorch: the learned matchers come from libmatchloc_learned.so, opened at
# their first use (src/matchers), which the matchers library builds along. Nor, thanks to
# src/io/lazy_imgcodecs.cc and --as-needed, OpenCV's imgcodecs, opened at the first image read or
# written.
add_executable(matchloc main.cc run_command.cc eval_command.cc synth_command.cc demo_command.cc
  features_command.cc train_command.cc calibrate_command.cc live.cc)
target_link_libraries(matchloc PRIVATE matchloc_pipeline matchloc_stage2_refine matchloc_synth matchloc_eval
  matchloc_lazy_imgcodecs CLI11::CLI11
  ${CMAKE_DL_LIBS})
target_link_options(matchloc PRIVATE -Wl,--as-needed)
matchloc_set_warnings(matchloc)
set_target_properties(matchloc PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
