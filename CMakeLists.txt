cmake_minimum_required(VERSION 3.18)
project(matchloc VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(MATCHLOC_BUILD_TESTS "Build the GoogleTest suite" ON)
option(MATCHLOC_BUILD_BENCHMARKS "Build the benchmark programs" ON)
set(MATCHLOC_SANITIZE "" CACHE STRING "Sanitizers to build with, e.g. address,undefined")
# Tests and benchmarks read real data from here and skip when it is absent.
set(MATCHLOC_SHARED_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../shared" CACHE PATH "The shared data folder")

include(cmake/Warnings.cmake)
include(cmake/Sanitizers.cmake)
include(cmake/Fuzzing.cmake)

# Eigen::all and index-list slicing (pose/) came with Eigen 3.4.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs features2d calib3d video videoio)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)  # SHA-256 of weights files in run configurations
# EXIF timestamps and focal lengths of a plain folder of photos (io/exif.h).
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBEXIF REQUIRED IMPORTED_TARGET libexif)

# The learned matchers and optical flow (src/deep) run on LibTorch; everything else builds and
# tests without it.
option(MATCHLOC_WITH_TORCH "Build the learned matchers and optical flow (LibTorch)" ON)
if(MATCHLOC_WITH_TORCH)
  find_package(Torch QUIET)
  if(NOT Torch_FOUND)
    message(FATAL_ERROR "LibTorch was not found: install it with scripts/install-deps.sh "
                        "(Debian's libtorch-dev), or configure with -DMATCHLOC_WITH_TORCH=OFF "
                        "to build without the learned matchers")
  endif()
endif()

# Bundle adjustment (src/ba/bundle_adjustment.cc) runs on Ceres; without it `--ba` is refused
# with a clear line and everything else builds and tests.
option(MATCHLOC_WITH_CERES "Build the bundle adjustment (Ceres)" ON)
if(MATCHLOC_WITH_CERES)
  find_package(Ceres 2 QUIET)
  if(NOT Ceres_FOUND)
    message(FATAL_ERROR "Ceres was not found: install it with scripts/install-deps.sh "
                        "(Debian's libceres-dev), or configure with -DMATCHLOC_WITH_CERES=OFF "
                        "to build without bundle adjustment")
  endif()
endif()

# The Python module (src/python). Debian's pybind11 and NumPy serve Debian's interpreter, which a
# pyenv or venv earlier on PATH would hide; instrumented builds leave it out (the interpreter
# would need the sanitizer runtime preloaded).
option(MATCHLOC_BUILD_PYTHON "Build the Python module (pybind11)" ON)
if(MATCHLOC_BUILD_PYTHON AND (MATCHLOC_SANITIZE OR MATCHLOC_BUILD_FUZZERS))
  message(STATUS "matchloc: no Python module in a sanitizer or fuzzer build")
  set(MATCHLOC_BUILD_PYTHON OFF)
endif()
if(MATCHLOC_BUILD_PYTHON)
  if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python_EXECUTABLE /usr/bin/python3)
  endif()
  set(PYBIND11_FINDPYTHON ON)
  find_package(pybind11 2.10 CONFIG)
  if(NOT pybind11_FOUND)
    message(FATAL_ERROR "pybind11 was not found: install it with scripts/install-deps.sh "
                        "(Debian's pybind11-dev), or configure with -DMATCHLOC_BUILD_PYTHON=OFF")
  endif()
endif()

add_subdirectory(src)

if(MATCHLOC_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

if(MATCHLOC_BUILD_BENCHMARKS)
  find_package(benchmark QUIET)
  add_subdirectory(bench)
endif()

if(MATCHLOC_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
