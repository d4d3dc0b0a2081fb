// SPDX-License-Identifier: BSD-3-Clause
//
// Qualitative spatial relations between objects, computed from their poses
// and dimensions as KnowRob's comp_spatial computables define them.
//
// An object is an oriented box: a rigid pose (the 4x4 matrix KnowRob stores
// as m00..m33 of a RotationMatrix3D) and its extents in the object's own frame,
// x = depthOfObject, y = widthOfObject, z = heightOfObject (KnowRob's order).
//
// Two semantics, chosen explicitly per query (see Semantics):
//  - kOriented (the default): exact box geometry. For boxes whose rotation is
//    a multiple of 90 degrees about the axes it gives exactly KnowRob hydro's
//    answers; for rotated boxes it stays correct (a cup inside a rotated
//    cupboard is inside, a cup just outside its rotated wall is outside).
//  - kKnowRobAabb: KnowRob hydro verbatim: the dimensions are taken as world
//    axis extents around the centre, rotation is ignored. Kept for comparison
//    with KnowRob; wrong for rotated objects, by design of that semantics.
//
// Relations and their tolerances (all in metres, world frame, z up):
//  in_ContGeneric(I, O)   every corner of I lies inside O grown by 0.05 m on
//                         each side (hydro: I's box within O's box +- 0.05).
//  on_Physical(T, B)      T's centre projects into B's (rotated) footprint and
//                         T's centre is strictly higher than B's centre.
//  comp_above_of(T, B)    T's centre projects into B's footprint and T's lowest
//                         point is at most 0.05 m below B's highest point (T
//                         is above B's top, not inside it).
//  comp_below_of(B, T)    comp_above_of(T, B).
//  comp_toTheLeftOf(L, R) |dx| <= 0.30, |dz| <= 0.30 between the centres and
//                         L's centre has the larger y.
//  comp_toTheRightOf(R, L) comp_toTheLeftOf(L, R).
//  comp_toTheSideOf(A, B) left or right of.
//  comp_inFrontOf(F, B)   F's centre has the larger x (the robot looks along -x).
//  comp_inCenterOf(I, O)  centres within 0.20 m on every axis.
// An object is never in a relation with itself.
#pragma once

#include <Eigen/Geometry>
#include <optional>
#include <string_view>

#include "somkb/geometry/oriented_box.h"

namespace somkb::geometry {

// The spatial relations somkb computes; names follow KnowRob's Prolog names.
enum class Relation {
  kInContGeneric,
  kOnPhysical,
  kAboveOf,
  kBelowOf,
  kToTheLeftOf,
  kToTheRightOf,
  kToTheSideOf,
  kInFrontOf,
  kInCenterOf,
};

// Prolog functor name of a relation ("in_ContGeneric", "comp_above_of", ...).
std::string_view RelationName(Relation relation);
// The relation with that Prolog functor name, if any.
std::optional<Relation> RelationFromName(std::string_view name);
// KnowRob's computable property local name ("in-ContGeneric", "aboveOf", ...).
std::string_view RelationPropertyName(Relation relation);
// The relation for a KnowRob property local name, if it is one of ours.
std::optional<Relation> RelationFromPropertyName(std::string_view local_name);

// Tolerances of the relations, in metres (documented in the file comment).
struct SpatialTolerances {
  double containment_margin = 0.05;
  double above_margin = 0.05;
  double side_max_dx = 0.30;
  double side_max_dz = 0.30;
  double center_max_offset = 0.20;
};

// True when `relation(a, b)` holds for two distinct objects' boxes.
bool Holds(Relation relation,
           const OrientedBox& a,
           const OrientedBox& b,
           Semantics semantics,
           const SpatialTolerances& tol = {});

// A world-axis region that contains every b with relation(a, b) (when
// `a_is_first` is true) or every a with relation(a, b) for the given box (when
// false), expressed against box bounds (`by_center` false) or centres (true).
// Used by the spatial index to find candidates; Holds() decides.
struct CandidateRegion {
  Eigen::AlignedBox3d region;
  bool by_center = false;
};
CandidateRegion CandidatesFor(Relation relation,
                              const OrientedBox& known,
                              bool known_is_first,
                              Semantics semantics,
                              const SpatialTolerances& tol = {});

}  // namespace somkb::geometry
