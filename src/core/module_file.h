// core: where a module that the program opens at its first use (libmatchloc_learned.so, the
// learned models; libmatchloc_video.so, video decoding) is found, so that every loader looks in
// the same places in the same order.
#pragma once

#include <filesystem>
#include <string>

namespace matchloc {

// $env_var when set, else ../lib/file_name beside the executable (the build tree's bin/ and
// lib/, or an installed prefix), else build_path (where this build put it, for programs
// elsewhere in the build tree such as the tests). Throws InputError naming `where` with every
// place it looked when none is a file: "<what> needs <file_name>, not found (looked for ...;
// set <env_var> to the file)".
std::filesystem::path find_module_file(const char* env_var, const std::string& file_name,
                                       const std::string& build_path, const std::string& where,
                                       const std::string& what);

}  // namespace matchloc
