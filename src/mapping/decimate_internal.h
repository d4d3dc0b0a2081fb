// SPDX-License-Identifier: BSD-3-Clause
//
// The CGAL edge collapse behind DecimateMesh (surface.h), in the separate
// GPL target somkb_mapping_gpl (decimate.cc); it needs nothing else of the
// mapping module, so the two static libraries have no cycle.
#pragma once

#include <cstddef>

#include "somkb/mapping/surface.h"

namespace somkb::mapping::internal {

// Quadric edge collapse of `mesh` to at most about target_triangles; the
// result may hold faces that collapsed to slivers (DecimateMesh repairs).
Status CollapseEdges(TriangleMesh& mesh, std::size_t target_triangles);

}  // namespace somkb::mapping::internal
