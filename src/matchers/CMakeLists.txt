matchloc_library(matchloc_matchers SOURCES factory.cc DEPS matchloc_matching) if (
    MATCHLOC_WITH_TORCH) target_link_libraries(matchloc_matchers PRIVATE matchloc_deep)
    target_compile_definitions(matchloc_matchers PRIVATE MATCHLOC_WITH_TORCH) endif()
