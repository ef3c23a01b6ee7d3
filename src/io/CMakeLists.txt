add_library(matchloc_io INTERFACE)  # placeholder until the layer lands
target_link_libraries(matchloc_io INTERFACE matchloc_core)
