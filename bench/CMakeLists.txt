# Benchmark programs: plain executables printing tables (not tests; run them by hand).
add_executable(bench_stage1 bench_stage1.cc)
target_link_libraries(bench_stage1 PRIVATE matchloc_pose matchloc_matchers matchloc_io CLI11::CLI11)
target_compile_definitions(bench_stage1 PRIVATE MATCHLOC_SHARED_DIR="${MATCHLOC_SHARED_DIR}")
matchloc_set_warnings(bench_stage1)
set_target_properties(bench_stage1 PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
