# stage2: the learned refiner of the paper's second stage. augment/ needs OpenCV and Eigen only;
# model/ (the networks and their loss) runs on LibTorch and builds only with it.
foreach(part augment model inputs refine train)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
