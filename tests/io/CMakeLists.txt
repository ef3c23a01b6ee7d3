matchloc_test(test_trajectory_io SOURCES trajectory_io_test.cc DEPS matchloc_io)
matchloc_test(test_sequence_io SOURCES sequence_io_test.cc DEPS matchloc_io)
matchloc_test(test_text_io SOURCES text_test.cc DEPS matchloc_io)
matchloc_test(test_safetensors SOURCES safetensors_test.cc DEPS matchloc_io)
