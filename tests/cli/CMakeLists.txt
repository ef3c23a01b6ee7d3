matchloc_test(test_cli SOURCES cli_test.cc DEPS opencv_core opencv_imgcodecs opencv_videoio nlohmann_json::nlohmann_json)
target_compile_definitions(test_cli PRIVATE MATCHLOC_CLI="$<TARGET_FILE:matchloc>")
add_dependencies(test_cli matchloc)
if(MATCHLOC_WITH_TORCH)
  target_compile_definitions(test_cli PRIVATE MATCHLOC_WITH_TORCH)  # the learned matchers' errors
endif()
if(MATCHLOC_WITH_CERES)
  target_compile_definitions(test_cli PRIVATE MATCHLOC_WITH_CERES)  # the default --ba window
endif()
