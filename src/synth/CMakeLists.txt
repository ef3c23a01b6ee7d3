matchloc_library(matchloc_synth
  SOURCES path.cc scene.cc render.cc sequence.cc write.cc
  DEPS matchloc_io opencv_core opencv_imgproc opencv_imgcodecs opencv_video
       nlohmann_json::nlohmann_json)
# The renderer traces hundreds of thousands of rays per frame and tests across the project render
# sequences: optimise it fully in every build type (sanitizers still instrument it) so that Debug
# and sanitizer test runs stay quick; -O3 renders ~1.5x faster than -O2 here.
target_compile_options(matchloc_synth PRIVATE -O3)
