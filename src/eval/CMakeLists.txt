add_library(matchloc_eval INTERFACE)  # placeholder until the layer lands
target_link_libraries(matchloc_eval INTERFACE matchloc_core)
