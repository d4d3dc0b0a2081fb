// SPDX-License-Identifier: BSD-3-Clause
//
// Registration of the core builtins into a Program.
#pragma once

#include "engine/cells.h"
#include "engine/program.h"

namespace somkb::engine::internal {

class Machine;

void RegisterCoreBuiltins(Program& program);
// The value of a Prolog flag (kUnset cell when there is no such flag).
Cell FlagValueForApi(Machine& m, AtomId name);

}  // namespace somkb::engine::internal
