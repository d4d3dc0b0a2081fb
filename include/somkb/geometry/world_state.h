// SPDX-License-Identifier: BSD-3-Clause
//
// The world at one instant: every perceived object's box as its perception
// valid at that time places it, with spatial indexes over box bounds and
// centres. Relation queries with one or both arguments unbound are answered
// through the indexes (output-sensitive, never all pairs tested).
//
// Thread safety: immutable after Build(); share it across threads freely.
#pragma once

#include <cstdint>
#include <memory>
#include <unordered_map>
#include <utility>
#include <vector>

#include "somkb/geometry/relations.h"
#include "somkb/geometry/spatial_index.h"

namespace somkb::geometry {

class WorldState {
 public:
  // One object in the state: its id (the store's term id) and its box.
  struct Entry {
    uint64_t object;
    OrientedBox box;
  };

  // Builds the state and its indexes for `semantics`.
  static std::shared_ptr<const WorldState> Build(std::vector<Entry> entries,
                                                 Semantics semantics,
                                                 SpatialTolerances tol = {});

  // The box of `object`, or nullptr when it is not in this state.
  const OrientedBox* Find(uint64_t object) const;

  // Does relation(a, b) hold? False when either object is absent or a == b.
  bool Holds(Relation relation, uint64_t a, uint64_t b) const;

  // Appends every b with relation(known, b) when `known_is_first`, else every
  // a with relation(a, known). Sorted by object id, no duplicates.
  void Related(Relation relation,
               uint64_t known,
               bool known_is_first,
               std::vector<uint64_t>* out) const;

  // Appends every pair (a, b) with relation(a, b), sorted.
  void AllPairs(Relation relation, std::vector<std::pair<uint64_t, uint64_t>>* out) const;

  Semantics semantics() const { return semantics_; }
  size_t size() const { return entries_.size(); }
  const std::vector<Entry>& entries() const { return entries_; }

 private:
  void Candidates(Relation relation,
                  size_t known,
                  bool known_is_first,
                  std::vector<uint32_t>* scratch) const;

  // Cheap necessary condition of relation(a, b) on the boxes' bounds, checked
  // before the exact test (which transforms 8 corners).
  bool MayHold(Relation relation, uint32_t a, uint32_t b) const;
  // How far in_ContGeneric's margin can grow a box's bounds per world axis.
  double ContainmentGrow() const;

  std::vector<Entry> entries_;
  std::vector<Eigen::AlignedBox3d> bounds_;  // entries_[i].box.Bounds(semantics_)
  std::unordered_map<uint64_t, uint32_t> position_;
  SpatialIndex bounds_index_;
  SpatialIndex center_index_;
  Semantics semantics_ = Semantics::kOriented;
  SpatialTolerances tol_;
};

}  // namespace somkb::geometry
