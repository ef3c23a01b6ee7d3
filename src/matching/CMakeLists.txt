add_library(matchloc_matching INTERFACE)  # placeholder until the layer lands
target_link_libraries(matchloc_matching INTERFACE matchloc_core)
