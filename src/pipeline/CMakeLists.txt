add_library(matchloc_pipeline INTERFACE)  # placeholder until the layer lands
target_link_libraries(matchloc_pipeline INTERFACE matchloc_core)
