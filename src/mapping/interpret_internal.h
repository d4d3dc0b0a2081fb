// SPDX-License-Identifier: BSD-3-Clause
//
// Stages of Interpret shared between interpret.cc, fronts.cc and
// surface_objects.cc.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "somkb/mapping/interpret.h"

namespace somkb::mapping::internal {

// Splits the front planes of `map` into single fronts, finds their handles
// (geometric and specular), classes the fronts and fits cabinet cuboids.
// Reads the planes' classes and the room's up; fills fronts, handles, cabinets.
Status FindFrontsAndHandles(const std::vector<PosedView>& views,
                            const InterpretOptions& options,
                            SemanticMap& map);

// The convex hull of 2-D points, anticlockwise, without repeated points
// (fewer than 3 distinct points come back as they are, sorted).
std::vector<Eigen::Vector2d> ConvexHull2d(std::vector<Eigen::Vector2d> points);

}  // namespace somkb::mapping::internal
