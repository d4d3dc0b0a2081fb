// SPDX-License-Identifier: BSD-3-Clause
//
// The library's C++ builtins (atoms and strings, format, sorting, ...),
// registered into every Engine at creation.
#include "somkb/engine/builtin.h"

namespace somkb::engine {

void RegisterLibraryBuiltins(BuiltinRegistry& /*registry*/) {}

}  // namespace somkb::engine
