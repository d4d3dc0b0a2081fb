// SPDX-License-Identifier: BSD-3-Clause
//
// Oriented boxes: an object's pose and its extents in its own frame, as the
// spatial relations, the box index and the map evaluators use them.
// Extents follow KnowRob's order: x = depthOfObject, y = widthOfObject,
// z = heightOfObject. All lengths in metres.
#pragma once

#include <Eigen/Geometry>
#include <array>

#include "somkb/geometry/pose.h"

namespace somkb::geometry {

// Which geometry a spatial relation is evaluated with: kOriented is exact box
// geometry; kKnowRobAabb is KnowRob hydro's, which takes the dimensions as
// world-axis extents around the centre and ignores rotation.
enum class Semantics { kOriented, kKnowRobAabb };

// An object's box: its pose in the world and its extents in its own frame.
struct OrientedBox {
  RigidTransform pose = RigidTransform::Identity();
  Eigen::Vector3d size = Eigen::Vector3d::Zero();  // x depth, y width, z height
  bool has_size = false;  // false when the object has no dimensions asserted

  // A box from a row-major 4x4 matrix (m00, m01, ..., m33).
  static OrientedBox FromRowMajor(const std::array<double, 16>& m,
                                  const Eigen::Vector3d& size,
                                  bool has_size = true);
  // A box from a translation and a unit quaternion (x, y, z, w as ROS orders it).
  static OrientedBox FromTranslationQuaternion(const Eigen::Vector3d& t,
                                               const Eigen::Quaterniond& q,
                                               const Eigen::Vector3d& size,
                                               bool has_size = true);

  Eigen::Vector3d center() const { return pose.translation(); }
  // The eight corners in world coordinates; corner i has +x half extent when
  // bit 0 of i is set, +y for bit 1, +z for bit 2.
  std::array<Eigen::Vector3d, 8> Corners() const;
  // The world axis-aligned bounds of the box under `semantics` (kKnowRobAabb:
  // centre +- size/2 ignoring rotation; kOriented: bounds of the rotated corners).
  Eigen::AlignedBox3d Bounds(Semantics semantics) const;
  double Volume() const { return size.prod(); }
  // True when world point `p` lies in the box grown by `margin` on every side
  // (the boundary counts as inside).
  bool Contains(const Eigen::Vector3d& p, double margin = 0) const;
};

// True when two boxes share at least one point (touching counts), decided
// exactly by the separating-axis test over the 15 candidate axes.
bool Overlap(const OrientedBox& a, const OrientedBox& b);

// The volume of the intersection of two boxes, exact up to rounding: the
// surfaces of each box clipped by the other close the intersection polytope,
// whose volume follows from the divergence theorem.
double IntersectionVolume(const OrientedBox& a, const OrientedBox& b);

// Intersection over union of two boxes' volumes, in [0, 1]; 0 when both are
// empty. Used to match reconstructed boxes to ground truth.
double IoU(const OrientedBox& a, const OrientedBox& b);

}  // namespace somkb::geometry
