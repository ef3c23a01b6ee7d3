# matchloc_matchers: the matchers by name. It never links LibTorch: the learned models live in
# libmatchloc_learned.so (learned.cc with matchloc_deep and LibTorch), which learned_loader.cc
# opens at the first learned name.
matchloc_library(matchloc_matchers SOURCES factory.cc learned_loader.cc DEPS matchloc_matching)
if(MATCHLOC_WITH_TORCH)
  # A module (no program links it) with hidden symbols but its entry point: its copies of the
  # static matchloc libraries neither clash with nor bind to the program's.
  add_library(matchloc_learned MODULE learned.cc)
  target_link_libraries(matchloc_learned PRIVATE matchloc_deep)
  target_link_options(matchloc_learned PRIVATE -Wl,--exclude-libs,ALL -Wl,--no-undefined)
  target_compile_definitions(matchloc_learned PRIVATE
    MATCHLOC_DEFAULT_MODELS_DIR="${MATCHLOC_SHARED_DIR}/models")
  set_target_properties(matchloc_learned PROPERTIES
    PREFIX "lib" LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib
    CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
  matchloc_set_warnings(matchloc_learned)

  # Built with whatever links the matchers; found beside bin/ (../lib) or at its build path.
  add_dependencies(matchloc_matchers matchloc_learned)
  target_compile_definitions(matchloc_matchers PRIVATE MATCHLOC_WITH_TORCH
    MATCHLOC_LEARNED_LIB_NAME="$<TARGET_FILE_NAME:matchloc_learned>"
    MATCHLOC_LEARNED_LIB_BUILD_PATH="$<TARGET_FILE:matchloc_learned>")
  target_link_libraries(matchloc_matchers PRIVATE ${CMAKE_DL_LIBS})
endif()
