# ba: multi-frame geometry after the two-view estimate: metric scale from the ground plane,
# scale carried over three views (Eigen and OpenCV), tracks, and the bundle adjustment of a
# window of frames (bundle_adjustment.h, a plain header; Ceres in a module, optional).
matchloc_library(matchloc_ba
  SOURCES ground_plane.cc carried_scale.cc scale_chain.cc tracks.cc bundle_loader.cc
  DEPS matchloc_pose)
if(MATCHLOC_WITH_CERES)
  # Ceres in a module opened at the first adjustment (bundle_module.h says why), with hidden
  # symbols but its entry point, its copy of matchloc_core neither clashing with nor binding to
  # the program's.
  add_library(matchloc_bundle MODULE bundle_adjustment.cc)
  target_link_libraries(matchloc_bundle PRIVATE matchloc_core opencv_core Ceres::ceres)
  target_include_directories(matchloc_bundle PRIVATE ${PROJECT_SOURCE_DIR}/src)
  # Every symbol resolved at link time, except in instrumented trees: clang leaves the sanitizer
  # and fuzzer runtimes to the executable that loads the module.
  if(NOT MATCHLOC_SANITIZE AND NOT MATCHLOC_BUILD_FUZZERS)
    target_link_options(matchloc_bundle PRIVATE -Wl,--no-undefined)
  endif()
  target_link_options(matchloc_bundle PRIVATE -Wl,--exclude-libs,ALL)
  set_target_properties(matchloc_bundle PROPERTIES
    PREFIX "lib" LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib
    CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
  matchloc_set_warnings(matchloc_bundle)
  # Built with whatever links ba; found beside bin/ (../lib) or at its build path.
  add_dependencies(matchloc_ba matchloc_bundle)
  target_compile_definitions(matchloc_ba PRIVATE MATCHLOC_WITH_CERES
    MATCHLOC_BUNDLE_LIB_NAME="$<TARGET_FILE_NAME:matchloc_bundle>"
    MATCHLOC_BUNDLE_LIB_BUILD_PATH="$<TARGET_FILE:matchloc_bundle>")
  target_link_libraries(matchloc_ba PRIVATE ${CMAKE_DL_LIBS})
endif()
