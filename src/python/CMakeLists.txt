# The `matchloc` Python module, in python/ of the build tree: PYTHONPATH=build/python python3.
pybind11_add_module(matchloc_python module.cc)
# OpenCV's imgcodecs (and GDAL's 120 libraries with it) opened at the first image read or written,
# as for the program (src/io/lazy_imgcodecs.cc): `import matchloc` goes without them.
target_link_libraries(matchloc_python PRIVATE matchloc_pipeline matchloc_eval matchloc_matchers
  matchloc_lazy_imgcodecs)
target_link_options(matchloc_python PRIVATE -Wl,--as-needed)
set_target_properties(matchloc_python PROPERTIES OUTPUT_NAME matchloc
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python)
matchloc_set_warnings(matchloc_python)
