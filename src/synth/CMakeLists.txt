add_library(matchloc_synth INTERFACE)  # placeholder until the layer lands
target_link_libraries(matchloc_synth INTERFACE matchloc_core)
