#include "core/module_file.h"

#include <cstdlib>
#include <system_error>
#include <vector>

#include "core/error.h"

namespace matchloc {

namespace fs = std::filesystem;

fs::path find_module_file(const char* env_var, const std::string& file_name,
                          const std::string& build_path, const std::string& where,
                          const std::string& what) {
  if (const char* env = std::getenv(env_var); env != nullptr && *env != '\0') return env;
  std::vector<fs::path> candidates;
  std::error_code error;
  const fs::path exe = fs::read_symlink("/proc/self/exe", error);
  if (!error) candidates.push_back(exe.parent_path().parent_path() / "lib" / file_name);
  candidates.emplace_back(build_path);
  std::string tried;
  for (const fs::path& candidate : candidates) {
    if (fs::is_regular_file(candidate, error)) return candidate;
    tried += (tried.empty() ? "" : ", ") + candidate.string();
  }
  throw InputError(where, what + " needs " + file_name + ", not found (looked for " + tried +
                              "; set " + env_var + " to the file)");
}

}  // namespace matchloc
