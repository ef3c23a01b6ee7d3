# The `matchloc` Python module, in python/ of the build tree: PYTHONPATH=build/python python3.
pybind11_add_module(matchloc_python module.cc)
target_link_libraries(matchloc_python PRIVATE matchloc_pipeline matchloc_eval matchloc_matchers)
set_target_properties(matchloc_python PROPERTIES OUTPUT_NAME matchloc
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python)
matchloc_set_warnings(matchloc_python)
