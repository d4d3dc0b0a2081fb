// SPDX-License-Identifier: BSD-3-Clause
//
// Convex-convex tests between shapes given as point sets (each shape is the
// convex hull of its points: a handle's hull against a front's box corners, a
// segmented part against a container), computed by libccd's GJK and MPR from
// the sets' support points; no hull is built.
//
// Boxes against boxes should use Overlap() of oriented_box.h: the
// separating-axis test is exact and faster (tests/bench/geometry).
#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

namespace somkb::geometry {

// How deep two convex shapes interpenetrate: moving the first by
// depth * direction (a unit vector) separates them; `position` is a point of
// the contact region.
struct Penetration {
  double depth = 0;
  Eigen::Vector3d direction = Eigen::Vector3d::Zero();
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
};

// True when the hulls of `a` and `b` intersect (GJK). Empty sets never do.
// Shapes closer than about 1e-9 m may be reported either way.
bool ConvexOverlap(const std::vector<Eigen::Vector3d>& a, const std::vector<Eigen::Vector3d>& b);

// The penetration of the hulls of `a` and `b` (MPR), or nullopt when they do
// not intersect.
std::optional<Penetration> ConvexPenetration(const std::vector<Eigen::Vector3d>& a,
                                             const std::vector<Eigen::Vector3d>& b);

}  // namespace somkb::geometry
