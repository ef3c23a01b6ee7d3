include(GoogleTest)

# matchloc_test(name SOURCES ... DEPS ...): one GoogleTest binary, registered with ctest.
function(matchloc_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} matchloc_test_support GTest::gtest_main)
  matchloc_set_warnings(${name})
  gtest_discover_tests(${name} TEST_PREFIX "${name}." DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 1800)
endfunction()

add_library(matchloc_test_support INTERFACE)
target_include_directories(matchloc_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(matchloc_test_support INTERFACE
  MATCHLOC_SHARED_DIR="${MATCHLOC_SHARED_DIR}")

set(layers core io synth matching matchers pose ba depth eval stage2 pipeline cli tools)
if(MATCHLOC_WITH_TORCH)
  list(APPEND layers deep)
endif()
if(MATCHLOC_BUILD_PYTHON)
  list(APPEND layers python)
endif()
if(MATCHLOC_BUILD_BENCHMARKS)
  list(APPEND layers bench)  # the benchmarks' pair sets
endif()
foreach(layer ${layers})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${layer}/CMakeLists.txt)
    add_subdirectory(${layer})
  endif()
endforeach()
