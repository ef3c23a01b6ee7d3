# MATCHLOC_BUILD_FUZZERS=ON builds fuzz/, the libFuzzer targets of the readers, and instruments
# every target for libFuzzer's coverage: configure a tree of its own with clang (fuzz/run.sh does,
# with AddressSanitizer and UndefinedBehaviorSanitizer).
option(MATCHLOC_BUILD_FUZZERS "Build the libFuzzer targets of the readers (clang only)" OFF)
if(MATCHLOC_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "MATCHLOC_BUILD_FUZZERS needs clang for libFuzzer: configure with "
                        "-DCMAKE_CXX_COMPILER=clang++ (fuzz/run.sh does)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
