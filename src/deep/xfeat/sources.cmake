# XFeat: the LibTorch backbone (any size), the cv::dnn backbone of the fixed 640x480 ONNX export,
# one post-processing for both, and the matchers "xfeat" and "xfeat-onnx".
target_sources(matchloc_deep PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/backbone.cc
  ${CMAKE_CURRENT_LIST_DIR}/detection.cc
  ${CMAKE_CURRENT_LIST_DIR}/xfeat.cc)
target_link_libraries(matchloc_deep PUBLIC opencv_dnn)
