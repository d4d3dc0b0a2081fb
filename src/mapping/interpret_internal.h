// SPDX-License-Identifier: BSD-3-Clause
//
// Stages of Interpret shared between interpret.cc and fronts.cc.
#pragma once

#include "somkb/mapping/interpret.h"

namespace somkb::mapping::internal {

// Splits the front planes of `map` into single fronts, finds their handles
// (geometric and specular), classes the fronts and fits cabinet cuboids.
// Reads the planes' classes and the room's up; fills fronts, handles, cabinets.
Status FindFrontsAndHandles(const std::vector<PosedView>& views,
                            const InterpretOptions& options,
                            SemanticMap& map);

}  // namespace somkb::mapping::internal
