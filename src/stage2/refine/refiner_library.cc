#include "stage2/refine/refiner_library.h"

#include "core/error.h"
#include "matchers/learned_loader.h"

namespace matchloc::stage2 {

const RefinerRegistry& refiner_registry(const std::string& where) {
  static const RefinerRegistry* registry = [&where] {
    const auto entry = reinterpret_cast<RefinerEntryPoint>(
        learned::entry_point(kRefinerEntryPoint, where, "the refiner"));
    const RefinerRegistry* r = entry();
    if (r == nullptr || r->abi_version != kRefinerAbiVersion ||
        r->registry_size != sizeof(RefinerRegistry) || r->job_size != sizeof(TrainJob))
      throw InputError(where,
                       "the learned-model library comes from another build of matchloc: "
                       "rebuild it with this one");
    return r;
  }();
  return *registry;
}

}  // namespace matchloc::stage2
