// SPDX-License-Identifier: BSD-3-Clause
//
// The reference (pre-optimisation) plane segmentation, for comparison tests.
#pragma once

#include "somkb/mapping/planes.h"

namespace somkb::mapping::test_support {

// SegmentPlanes as first written: slower, the same result by construction.
Result<PlaneSegmentation> SegmentPlanesReference(const View& view,
                                                 const PlaneSegmentOptions& options = {});

}  // namespace somkb::mapping::test_support
