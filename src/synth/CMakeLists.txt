matchloc_library(matchloc_synth
  SOURCES path.cc scene.cc render.cc sequence.cc write.cc
  DEPS matchloc_io opencv_core opencv_imgproc opencv_imgcodecs opencv_video
       nlohmann_json::nlohmann_json)
# The renderer traces hundreds of thousands of rays per frame and tests across the project render
# sequences: optimise it in every build type (sanitizers still instrument it) so that Debug and
# sanitizer test runs stay quick.
target_compile_options(matchloc_synth PRIVATE -O2)
