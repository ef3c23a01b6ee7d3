// io: the SHA-256 of a file (OpenSSL's libcrypto), so that a run's configuration names the exact
// weights it used.
#pragma once

#include <string>

namespace matchloc::io {

// Lower-case hex digest; throws InputError naming the file when it cannot be read.
std::string sha256_of_file(const std::string& path);

}  // namespace matchloc::io
