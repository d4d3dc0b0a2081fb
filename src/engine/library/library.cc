// SPDX-License-Identifier: BSD-3-Clause
//
// The library's C++ builtins (atoms and strings, format, sorting), registered
// into every Engine at creation. The Prolog half of the library (lists,
// apply, bagof/setof, aggregate_all, must_be) is in the .pl files beside this.
#include "engine/library/library_internal.h"
#include "somkb/engine/builtin.h"

namespace somkb::engine {

void RegisterLibraryBuiltins(BuiltinRegistry& registry) {
  library::RegisterAtomBuiltins(registry);
  library::RegisterSortBuiltins(registry);
  library::RegisterListBuiltins(registry);
  library::RegisterFormatBuiltins(registry);
  library::RegisterStreamBuiltins(registry);
  library::RegisterSystemBuiltins(registry);
  library::RegisterHttpOpenBuiltins(registry);
  library::RegisterFrameBuiltins(registry);
}

}  // namespace somkb::engine
