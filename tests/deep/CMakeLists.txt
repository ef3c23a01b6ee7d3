# Each model family adds its test binary from its own file.
foreach(family common loftr xfeat aliked raft midas)
  include(${CMAKE_CURRENT_SOURCE_DIR}/${family}.cmake OPTIONAL)
endforeach()
