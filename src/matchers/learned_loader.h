// Internal to matchers/: opens libmatchloc_learned.so (learned.h) at the first use of a learned
// name, so that the program and its classical matchers never load LibTorch.
#pragma once

#include <string>
#include <vector>

#include "matchers/learned.h"

namespace matchloc::learned {

// The learned names, known without opening the library (and checked against it once open).
// In the order users see them; empty where matchloc was built without LibTorch.
const std::vector<std::string>& matcher_names();
const std::vector<std::string>& flow_estimator_names();
const std::vector<std::string>& depth_model_names();

// Names every model that needs the library, built or not: a learned name asked of a build
// without LibTorch is told so instead of being unknown.
bool is_learned_matcher(const std::string& name);
bool is_learned_flow_estimator(const std::string& name);
bool is_learned_depth_model(const std::string& name);

// The library's registry, opened on the first call: $MATCHLOC_LEARNED_LIB when set, else
// ../lib/libmatchloc_learned.so beside the executable, else the file this build made.
// OMP_WAIT_POLICY is set to PASSIVE first unless the user set it (libgomp, loaded with
// LibTorch, reads it once), and the thread count last given to set_threads is applied.
// InputError(where, ...) naming `name` without LibTorch or the library, or naming the file and
// dlerror() when it cannot be opened.
const Registry& registry(const std::string& where, const std::string& name);

// Another exported function of the same library (stage 2's refiner registry), opening the
// library as registry() does. InputError as registry(), or when the symbol is missing.
void* entry_point(const char* symbol, const std::string& where, const std::string& name);

// Whether the library has been opened in this process.
bool loaded();

// LibTorch's threads: applied now when the library is open, else when it is opened.
void set_threads(int threads);

}  // namespace matchloc::learned
