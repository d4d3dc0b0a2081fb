// SPDX-License-Identifier: BSD-3-Clause
#include "somkb/geometry/relations.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace somkb::geometry {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct RelationNames {
  Relation relation;
  std::string_view functor;
  std::string_view property;
};

// Property local names as KnowRob's comp_spatial.owl and knowrob.owl name them.
constexpr RelationNames kNames[] = {
    {Relation::kInContGeneric, "in_ContGeneric", "in-ContGeneric"},
    {Relation::kOnPhysical, "on_Physical", "on-Physical"},
    {Relation::kAboveOf, "comp_above_of", "aboveOf"},
    {Relation::kBelowOf, "comp_below_of", "belowOf"},
    {Relation::kToTheLeftOf, "comp_toTheLeftOf", "toTheLeftOf"},
    {Relation::kToTheRightOf, "comp_toTheRightOf", "toTheRightOf"},
    {Relation::kToTheSideOf, "comp_toTheSideOf", "toTheSideOf"},
    {Relation::kInFrontOf, "comp_inFrontOf", "inFrontOf-Generally"},
    {Relation::kInCenterOf, "comp_inCenterOf", "inCenterOf"},
};

using Point2 = Eigen::Vector2d;

double Cross(const Point2& o, const Point2& a, const Point2& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

// Convex hull (counter-clockwise, Andrew's monotone chain) of the box's
// corners projected onto the xy plane: the footprint of a box in any rotation.
std::vector<Point2> Footprint(const OrientedBox& box) {
  std::vector<Point2> pts;
  pts.reserve(8);
  for (const auto& c : box.Corners()) pts.emplace_back(c.x(), c.y());
  std::sort(pts.begin(), pts.end(), [](const Point2& a, const Point2& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  std::vector<Point2> hull(2 * pts.size());
  size_t k = 0;
  for (size_t i = 0; i < pts.size(); ++i) {
    while (k >= 2 && Cross(hull[k - 2], hull[k - 1], pts[i]) <= 0) --k;
    hull[k++] = pts[i];
  }
  for (size_t i = pts.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && Cross(hull[k - 2], hull[k - 1], pts[i - 1]) <= 0) --k;
    hull[k++] = pts[i - 1];
  }
  hull.resize(k > 1 ? k - 1 : k);
  return hull;
}

// A point on the footprint boundary counts as inside, as in KnowRob's
// objectAtPoint2D (=< comparisons); a tiny slack absorbs rounding of rotations.
bool InFootprint(const OrientedBox& bottom, const Point2& p, Semantics semantics) {
  if (!bottom.has_size) return false;
  if (semantics == Semantics::kKnowRobAabb) {
    const Eigen::Vector3d c = bottom.center();
    return std::abs(p.x() - c.x()) <= 0.5 * bottom.size.x() &&
           std::abs(p.y() - c.y()) <= 0.5 * bottom.size.y();
  }
  const std::vector<Point2> hull = Footprint(bottom);
  if (hull.size() < 3) return false;  // a box seen edge-on has no area
  constexpr double kSlack = 1e-9;
  for (size_t i = 0; i < hull.size(); ++i) {
    const Point2& a = hull[i];
    const Point2& b = hull[(i + 1) % hull.size()];
    if (Cross(a, b, p) < -kSlack * (b - a).norm()) return false;
  }
  return true;
}

double LowestZ(const OrientedBox& box, Semantics semantics) {
  if (!box.has_size) return box.center().z();
  return box.Bounds(semantics).min().z();
}

double HighestZ(const OrientedBox& box, Semantics semantics) {
  if (!box.has_size) return box.center().z();
  return box.Bounds(semantics).max().z();
}

bool InContGeneric(const OrientedBox& inner,
                   const OrientedBox& outer,
                   Semantics semantics,
                   double margin) {
  if (!inner.has_size || !outer.has_size) return false;
  if (semantics == Semantics::kKnowRobAabb) {
    const Eigen::AlignedBox3d i = inner.Bounds(semantics);
    const Eigen::AlignedBox3d o = outer.Bounds(semantics);
    for (int k = 0; k < 3; ++k) {
      if (i.min()[k] < o.min()[k] - margin || i.max()[k] > o.max()[k] + margin) return false;
    }
    return true;
  }
  const Eigen::Isometry3d to_outer = outer.pose.inverse();
  const Eigen::Vector3d half = 0.5 * outer.size + Eigen::Vector3d::Constant(margin);
  constexpr double kSlack = 1e-9;
  for (const auto& corner : inner.Corners()) {
    const Eigen::Vector3d local = to_outer * corner;
    for (int k = 0; k < 3; ++k) {
      if (std::abs(local[k]) > half[k] + kSlack) return false;
    }
  }
  return true;
}

bool LeftOf(const OrientedBox& left, const OrientedBox& right, const SpatialTolerances& tol) {
  const Eigen::Vector3d l = left.center();
  const Eigen::Vector3d r = right.center();
  return std::abs(l.x() - r.x()) <= tol.side_max_dx && std::abs(l.z() - r.z()) <= tol.side_max_dz &&
         l.y() > r.y();
}

bool AboveOf(const OrientedBox& top,
             const OrientedBox& bottom,
             Semantics semantics,
             const SpatialTolerances& tol) {
  const Eigen::Vector3d t = top.center();
  return InFootprint(bottom, Point2(t.x(), t.y()), semantics) &&
         LowestZ(top, semantics) >= HighestZ(bottom, semantics) - tol.above_margin &&
         t.z() > bottom.center().z();
}

Eigen::AlignedBox3d Column(double x, double y, double zmin, double zmax) {
  return Eigen::AlignedBox3d(Eigen::Vector3d(x, y, zmin), Eigen::Vector3d(x, y, zmax));
}

Eigen::AlignedBox3d Grown(Eigen::AlignedBox3d box, double by) {
  box.min().array() -= by;
  box.max().array() += by;
  return box;
}

}  // namespace

std::string_view RelationName(Relation relation) {
  for (const auto& n : kNames) {
    if (n.relation == relation) return n.functor;
  }
  return "";
}

std::optional<Relation> RelationFromName(std::string_view name) {
  for (const auto& n : kNames) {
    if (n.functor == name) return n.relation;
  }
  return std::nullopt;
}

std::string_view RelationPropertyName(Relation relation) {
  for (const auto& n : kNames) {
    if (n.relation == relation) return n.property;
  }
  return "";
}

std::optional<Relation> RelationFromPropertyName(std::string_view local_name) {
  for (const auto& n : kNames) {
    if (n.property == local_name) return n.relation;
  }
  return std::nullopt;
}

bool Holds(Relation relation,
           const OrientedBox& a,
           const OrientedBox& b,
           Semantics semantics,
           const SpatialTolerances& tol) {
  switch (relation) {
    case Relation::kInContGeneric:
      return InContGeneric(a, b, semantics, tol.containment_margin);
    case Relation::kOnPhysical: {
      const Eigen::Vector3d t = a.center();
      return InFootprint(b, Point2(t.x(), t.y()), semantics) && t.z() > b.center().z();
    }
    case Relation::kAboveOf:
      return AboveOf(a, b, semantics, tol);
    case Relation::kBelowOf:
      return AboveOf(b, a, semantics, tol);
    case Relation::kToTheLeftOf:
      return LeftOf(a, b, tol);
    case Relation::kToTheRightOf:
      return LeftOf(b, a, tol);
    case Relation::kToTheSideOf:
      return LeftOf(a, b, tol) || LeftOf(b, a, tol);
    case Relation::kInFrontOf:
      return a.center().x() > b.center().x();
    case Relation::kInCenterOf:
      return ((a.center() - b.center()).cwiseAbs().array() <= tol.center_max_offset).all();
  }
  return false;
}

CandidateRegion CandidatesFor(Relation relation,
                              const OrientedBox& known,
                              bool known_is_first,
                              Semantics semantics,
                              const SpatialTolerances& tol) {
  const Eigen::Vector3d c = known.center();
  const Eigen::AlignedBox3d bounds = known.Bounds(semantics);
  // Mirror relations onto their base form with the roles swapped.
  switch (relation) {
    case Relation::kBelowOf:
      return CandidatesFor(Relation::kAboveOf, known, !known_is_first, semantics, tol);
    case Relation::kToTheRightOf:
      return CandidatesFor(Relation::kToTheLeftOf, known, !known_is_first, semantics, tol);
    default:
      break;
  }
  switch (relation) {
    case Relation::kInContGeneric:
      // The other box's bounds overlap ours: it contains us or we contain it.
      // Twice the margin covers the rotated growth of an oriented box.
      return {Grown(bounds, 2.0 * tol.containment_margin), false};
    case Relation::kOnPhysical:
      if (known_is_first) return {Column(c.x(), c.y(), -kInf, c.z()), false};
      return {Eigen::AlignedBox3d(Eigen::Vector3d(bounds.min().x(), bounds.min().y(), c.z()),
                                  Eigen::Vector3d(bounds.max().x(), bounds.max().y(), kInf)),
              true};
    case Relation::kAboveOf:
      if (known_is_first) {
        return {Column(c.x(), c.y(), -kInf, LowestZ(known, semantics) + tol.above_margin), false};
      }
      return {Eigen::AlignedBox3d(Eigen::Vector3d(bounds.min().x(), bounds.min().y(),
                                                  HighestZ(known, semantics) - tol.above_margin),
                                  Eigen::Vector3d(bounds.max().x(), bounds.max().y(), kInf)),
              true};
    case Relation::kToTheLeftOf: {
      const double ylo = known_is_first ? -kInf : c.y();
      const double yhi = known_is_first ? c.y() : kInf;
      return {Eigen::AlignedBox3d(
                  Eigen::Vector3d(c.x() - tol.side_max_dx, ylo, c.z() - tol.side_max_dz),
                  Eigen::Vector3d(c.x() + tol.side_max_dx, yhi, c.z() + tol.side_max_dz)),
              true};
    }
    case Relation::kToTheSideOf:
      return {Eigen::AlignedBox3d(
                  Eigen::Vector3d(c.x() - tol.side_max_dx, -kInf, c.z() - tol.side_max_dz),
                  Eigen::Vector3d(c.x() + tol.side_max_dx, kInf, c.z() + tol.side_max_dz)),
              true};
    case Relation::kInFrontOf: {
      const double xlo = known_is_first ? -kInf : c.x();
      const double xhi = known_is_first ? c.x() : kInf;
      return {
          Eigen::AlignedBox3d(Eigen::Vector3d(xlo, -kInf, -kInf), Eigen::Vector3d(xhi, kInf, kInf)),
          true};
    }
    case Relation::kInCenterOf:
      return {Eigen::AlignedBox3d(c - Eigen::Vector3d::Constant(tol.center_max_offset),
                                  c + Eigen::Vector3d::Constant(tol.center_max_offset)),
              true};
    case Relation::kBelowOf:
    case Relation::kToTheRightOf:
      break;
  }
  return {Eigen::AlignedBox3d(Eigen::Vector3d::Constant(-kInf), Eigen::Vector3d::Constant(kInf)),
          true};
}

}  // namespace somkb::geometry
