// The program's and the Python module's image reading and writing with OpenCV's imgcodecs opened
// at the first call.
// Debian's libopencv_imgcodecs links GDAL and with it some 120 more libraries, whose loading
// took most of the program's start-up once LibTorch was gone (about 0.15 s of the 0.2 s of
// `matchloc --help`); help, eval and a run up to its first image go without them. The program
// calls imgcodecs' cv::imread and cv::imwrite only: they are defined here with imgcodecs' own
// signatures and forward to it, and the linker, told --as-needed (CMakeLists.txt), then drops
// libopencv_imgcodecs from the program. A new imgcodecs function used anywhere makes the
// program link the library again, which tests/cli (ClassicalCommandsDoNotLoadLibTorch) and
// tests/python (test_import_loads_no_image_codecs) notice.
#include <dlfcn.h>

#include <opencv2/imgcodecs.hpp>
#include <stdexcept>
#include <string>

namespace cv {
namespace {

// Never closed; a library that cannot be opened is an internal error (exit 1).
void* function_of_imgcodecs(const char* mangled_name) {
  static void* const library = [] {
    void* handle = ::dlopen(MATCHLOC_IMGCODECS_LIB, RTLD_NOW | RTLD_LOCAL);
    if (handle == nullptr)
      throw std::runtime_error(std::string("cannot load " MATCHLOC_IMGCODECS_LIB ": ") +
                               ::dlerror());
    return handle;
  }();
  void* function = ::dlsym(library, mangled_name);
  if (function == nullptr)
    throw std::runtime_error(std::string(MATCHLOC_IMGCODECS_LIB " has no ") + mangled_name);
  return function;
}

}  // namespace

Mat imread(const String& filename, int flags) {
  using Imread = Mat (*)(const String&, int);
  static const auto real = reinterpret_cast<Imread>(function_of_imgcodecs(
      "_ZN2cv6imreadERKNSt7__cxx1112basic_stringIcSt11char_traitsIcESaIcEEEi"));
  return real(filename, flags);
}

bool imwrite(const String& filename, InputArray img, const std::vector<int>& params) {
  using Imwrite = bool (*)(const String&, InputArray, const std::vector<int>&);
  static const auto real = reinterpret_cast<Imwrite>(function_of_imgcodecs(
      "_ZN2cv7imwriteERKNSt7__cxx1112basic_stringIcSt11char_traitsIcESaIcEEERKNS_"
      "11_InputArrayERKSt6vectorIiSaIiEE"));
  return real(filename, img, params);
}

}  // namespace cv
