matchloc_library(matchloc_io
  SOURCES text.cc trajectory_io.cc sequence.cc folder_format.cc kitti_format.cc tum_format.cc
          aisg_format.cc image_folder_format.cc video_format.cc exif.cc camera_json.cc image.cc
          safetensors.cc sha256.cc frame_feed.cc
  DEPS matchloc_core opencv_core opencv_imgcodecs nlohmann_json::nlohmann_json)
target_link_libraries(matchloc_io PRIVATE OpenSSL::Crypto PkgConfig::LIBEXIF ${CMAKE_DL_LIBS})

# Videos: OpenCV's videoio in a module opened at the first video (video_decoder.h says why).
add_library(matchloc_video MODULE video_decoder_module.cc)
target_include_directories(matchloc_video PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(matchloc_video PRIVATE opencv_core opencv_imgcodecs opencv_videoio)
# Every symbol resolved at link time, except in instrumented trees: clang leaves the sanitizer
# and fuzzer runtimes to the executable that loads the module.
if(NOT MATCHLOC_SANITIZE AND NOT MATCHLOC_BUILD_FUZZERS)
  target_link_options(matchloc_video PRIVATE -Wl,--no-undefined)
endif()
set_target_properties(matchloc_video PROPERTIES
  PREFIX "lib" LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib CXX_VISIBILITY_PRESET hidden)
matchloc_set_warnings(matchloc_video)
# Built with whatever links io; found beside bin/ (../lib) or at its build path.
add_dependencies(matchloc_io matchloc_video)
target_compile_definitions(matchloc_io PRIVATE
  MATCHLOC_VIDEO_LIB_NAME="$<TARGET_FILE_NAME:matchloc_video>"
  MATCHLOC_VIDEO_LIB_BUILD_PATH="$<TARGET_FILE:matchloc_video>")

# cv::imread and cv::imwrite forwarded to imgcodecs, opened at the first call (lazy_imgcodecs.cc
# says why), for the program and the Python module, which link it with --as-needed.
add_library(matchloc_lazy_imgcodecs OBJECT lazy_imgcodecs.cc)
target_link_libraries(matchloc_lazy_imgcodecs PUBLIC opencv_core ${CMAKE_DL_LIBS})
set_target_properties(matchloc_lazy_imgcodecs PROPERTIES POSITION_INDEPENDENT_CODE ON)
# By its soname where OpenCV's package names it (an update of the same version keeps it).
get_target_property(imgcodecs_lib opencv_imgcodecs IMPORTED_SONAME_RELEASE)
if(NOT imgcodecs_lib)
  set(imgcodecs_lib "$<TARGET_FILE:opencv_imgcodecs>")
endif()
target_compile_definitions(matchloc_lazy_imgcodecs PRIVATE MATCHLOC_IMGCODECS_LIB="${imgcodecs_lib}")
matchloc_set_warnings(matchloc_lazy_imgcodecs)
