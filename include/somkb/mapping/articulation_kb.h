// SPDX-License-Identifier: BSD-3-Clause
//
// The articulation learner as KB predicates, through reason's extension point:
//   articulation_model(+Object, -Model): Model is prismatic([X,Y,Z], Lower, Upper),
//     revolute([X,Y,Z], [OX,OY,OZ], Lower, Upper) or rigid, learnt when asked
//     from the TouchPerception poses of Object's openingTrajectory points.
//   opening_pose(+Object, +Q, -Pose): the handle's pose (row-major 4x4 list)
//     at configuration Q (m or rad from the closed pose) along that model.
// Thread safety: registration is guarded by reason's registry.
#pragma once

#include "somkb/base/status.h"

namespace somkb::mapping {

// Registers the "articulation" extension (builtins and rules) for every KB
// opened afterwards. Idempotent: a second call is OK and changes nothing.
Status RegisterArticulationExtension();

}  // namespace somkb::mapping
