# tools/convert_weights.py, run with /usr/bin/python3 on the checkpoints of ../shared/models.
matchloc_test(test_convert_weights SOURCES convert_weights_test.cc DEPS matchloc_io)
target_compile_definitions(test_convert_weights PRIVATE
  MATCHLOC_CONVERT_WEIGHTS="${PROJECT_SOURCE_DIR}/tools/convert_weights.py")
