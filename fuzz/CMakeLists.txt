# libFuzzer targets, one per reader (fuzz/run.sh builds and runs them; see the README). The
# readers' libraries get libFuzzer's coverage instrumentation from cmake/Fuzzing.cmake.
function(matchloc_fuzzer name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  matchloc_set_warnings(${name})
endfunction()

matchloc_fuzzer(fuzz_trajectory SOURCES trajectory_fuzzer.cc DEPS matchloc_io)
matchloc_fuzzer(fuzz_camera_json SOURCES camera_json_fuzzer.cc DEPS matchloc_io)
matchloc_fuzzer(fuzz_frames_csv SOURCES frames_csv_fuzzer.cc DEPS matchloc_io)
matchloc_fuzzer(fuzz_aisg_csv SOURCES aisg_csv_fuzzer.cc DEPS matchloc_io)
matchloc_fuzzer(fuzz_safetensors SOURCES safetensors_fuzzer.cc DEPS matchloc_io)
matchloc_fuzzer(fuzz_tum_rgb SOURCES tum_rgb_fuzzer.cc DEPS matchloc_io)
matchloc_fuzzer(fuzz_kitti SOURCES kitti_fuzzer.cc DEPS matchloc_io)
matchloc_fuzzer(fuzz_flo SOURCES flo_fuzzer.cc DEPS matchloc_synth)
