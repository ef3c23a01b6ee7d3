# The Python module's tests (unittest), with the interpreter it was built for; synthetic
# sequences come from the matchloc executable, KITTI from ../shared.
add_test(NAME python.module
  COMMAND ${Python_EXECUTABLE} -m unittest discover -s ${CMAKE_CURRENT_SOURCE_DIR} -v)
set_tests_properties(python.module PROPERTIES TIMEOUT 1800 ENVIRONMENT
  "PYTHONPATH=${PROJECT_BINARY_DIR}/python;MATCHLOC_CLI=$<TARGET_FILE:matchloc>;MATCHLOC_SHARED_DIR=${MATCHLOC_SHARED_DIR}")
