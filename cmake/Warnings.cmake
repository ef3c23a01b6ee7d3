# matchloc_set_warnings(target): strict warnings everywhere, errors in Debug builds so that
# warnings are fixed while developing but a user's newer compiler cannot break a Release build.
function(matchloc_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic $<$<CONFIG:Debug>:-Werror>)
endfunction()

# matchloc_library(name SOURCES ... DEPS ...): one library per layer, headers under src/.
# Position-independent, as libmatchloc_learned.so (src/matchers) links some of them; without
# semantic interposition, so that the compiler still inlines and calls them directly.
function(matchloc_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_library(${name} ${ARG_SOURCES})
  target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(${name} PUBLIC ${ARG_DEPS})
  set_target_properties(${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  target_compile_options(${name} PRIVATE -fno-semantic-interposition)
  matchloc_set_warnings(${name})
endfunction()
