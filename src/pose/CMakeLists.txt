add_library(matchloc_pose INTERFACE)  # placeholder until the layer lands
target_link_libraries(matchloc_pose INTERFACE matchloc_core)
