# Benchmark programs: plain executables printing tables (not tests; run them by hand).
add_executable(bench_stage1 bench_stage1.cc)
target_link_libraries(bench_stage1 PRIVATE matchloc_pose matchloc_matchers matchloc_io CLI11::CLI11)
target_compile_definitions(bench_stage1 PRIVATE MATCHLOC_SHARED_DIR="${MATCHLOC_SHARED_DIR}")
matchloc_set_warnings(bench_stage1)
set_target_properties(bench_stage1 PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

# Image pairs with ground truth (sequences, SuperGlue pair lists); a library for its tests.
add_library(matchloc_bench_pairs STATIC pair_sets.cc)
target_include_directories(matchloc_bench_pairs PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(matchloc_bench_pairs PUBLIC matchloc_matching matchloc_io)
matchloc_set_warnings(matchloc_bench_pairs)

add_executable(bench_matchers bench_matchers.cc)
target_link_libraries(bench_matchers PRIVATE matchloc_bench_pairs matchloc_pose matchloc_matchers
  matchloc_eval matchloc_io nlohmann_json::nlohmann_json CLI11::CLI11)
target_compile_definitions(bench_matchers PRIVATE MATCHLOC_SHARED_DIR="${MATCHLOC_SHARED_DIR}")
# The learned matchers load through matchers/ (libmatchloc_learned.so, opened at first use, with
# the OpenMP wait policy set before LibTorch loads).
matchloc_set_warnings(bench_matchers)
set_target_properties(bench_matchers PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

if(MATCHLOC_WITH_TORCH)
  add_executable(bench_refiner bench_refiner.cc)
  target_link_libraries(bench_refiner PRIVATE matchloc_stage2_model matchloc_deep CLI11::CLI11)
  matchloc_set_warnings(bench_refiner)
  set_target_properties(bench_refiner PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
endif()
