// SPDX-License-Identifier: BSD-3-Clause
//
// Rigid poses as every module exchanges them: an Eigen isometry in memory, and
// the 16 numbers of a row-major 4x4 matrix (m00, m01, ..., m33) on the wire,
// in the store (KnowRob's RotationMatrix3D) and in the Prolog pose lists.
#pragma once

#include <Eigen/Geometry>
#include <array>

namespace somkb::geometry {

// A rigid transform (rotation + translation) in metres: world_from_object for
// object poses, world_from_camera for camera poses.
using RigidTransform = Eigen::Isometry3d;

// The transform of a row-major 4x4 matrix. The last row is taken as (0 0 0 1)
// whatever it holds, as KnowRob reads m30..m33.
RigidTransform FromRowMajor(const std::array<double, 16>& m);
// The row-major 4x4 matrix of a transform.
std::array<double, 16> ToRowMajor(const RigidTransform& pose);

}  // namespace somkb::geometry
