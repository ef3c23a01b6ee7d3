# One file per part of stage2 (augment.cmake, model.cmake), so that they can be developed apart.
foreach(part augment model inputs refine train)
  include(${CMAKE_CURRENT_LIST_DIR}/${part}.cmake OPTIONAL)
endforeach()
