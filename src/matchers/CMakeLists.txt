matchloc_library(matchloc_matchers SOURCES factory.cc DEPS matchloc_matching)
if(MATCHLOC_WITH_TORCH)
  target_sources(matchloc_matchers PRIVATE learned.cc)
  target_link_libraries(matchloc_matchers PRIVATE matchloc_deep)
  target_compile_definitions(matchloc_matchers PRIVATE MATCHLOC_WITH_TORCH
    MATCHLOC_DEFAULT_MODELS_DIR="${MATCHLOC_SHARED_DIR}/models")
endif()
