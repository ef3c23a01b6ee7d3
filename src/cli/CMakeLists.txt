add_executable(matchloc main.cc run_command.cc eval_command.cc synth_command.cc demo_command.cc)
target_link_libraries(matchloc PRIVATE matchloc_pipeline matchloc_synth matchloc_eval CLI11::CLI11)
matchloc_set_warnings(matchloc)
set_target_properties(matchloc PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
