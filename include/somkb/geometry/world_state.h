// SPDX-License-Identifier: BSD-3-Clause
//
// The world at one instant: every perceived object's box as its perception
// valid at that time places it, with spatial indexes over box bounds and
// centres. Relation queries with one or both arguments unbound are answered
// through the indexes (output-sensitive, never all pairs tested). A state
// for the next perception is made from the previous one by Update(), which
// shares its indexes (see there).
//
// Thread safety: immutable after Build(); share it across threads freely.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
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
  // A change of one object: its new box, or none when it leaves the state.
  struct Change {
    uint64_t object;
    std::optional<OrientedBox> box;
  };

  // Builds the state and its indexes for `semantics`.
  static std::shared_ptr<const WorldState> Build(std::vector<Entry> entries,
                                                 Semantics semantics,
                                                 SpatialTolerances tol = {});

  // This state with `changes` applied (later changes of an object win). The
  // result shares this state's indexes and keeps the changed objects in a
  // small overlay beside them, so it costs O(overlay), not O(n log n); once
  // the overlay outgrows OverlayLimit() everything is indexed afresh.
  std::shared_ptr<const WorldState> Update(const std::vector<Change>& changes) const;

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

  // Appends every pair (a, b) with relation(a, b), sorted. The pairs among
  // the indexed objects are found once per index and shared by every state
  // updated from it; an updated state adds those of its overlay objects, so
  // that all pairs right after a tell costs O(pairs + overlay), not a scan
  // of every object.
  void AllPairs(Relation relation, std::vector<std::pair<uint64_t, uint64_t>>* out) const;

  // Every object and its box, by object id.
  std::vector<Entry> Entries() const;

  Semantics semantics() const { return semantics_; }
  size_t size() const { return size_; }
  // Objects kept beside the indexes (changed since they were built).
  size_t overlay_size() const { return extra_.size(); }
  // The overlay size past which Update() indexes everything afresh: about
  // 2 sqrt(n), between 64 and 1024, so that neither the overlay scan of an
  // ask nor the amortised rebuild of a tell dominates.
  size_t OverlayLimit() const;

 private:
  // What Build() indexes; shared by every state updated from it.
  struct Indexed {
    std::vector<Entry> entries;               // by object id
    std::vector<Eigen::AlignedBox3d> bounds;  // entries[i].box.Bounds(semantics)
    std::unordered_map<uint64_t, uint32_t> position;
    SpatialIndex bounds_index;
    SpatialIndex center_index;
    // All pairs among `entries` per relation, found on first use (null when
    // there were too many to keep: they are found again each time).
    using Pairs = std::vector<std::pair<uint64_t, uint64_t>>;
    static constexpr size_t kRelations = static_cast<size_t>(Relation::kInCenterOf) + 1;
    mutable std::array<std::once_flag, kRelations> pairs_once;
    mutable std::array<std::unique_ptr<const Pairs>, kRelations> pairs;
  };
  // An object as the relation tests see it.
  struct Item {
    const Entry* entry;
    const Eigen::AlignedBox3d* bounds;
  };

  std::optional<Item> Lookup(uint64_t object) const;
  // Every pair among the objects of this state, one index query per object.
  void ScanPairs(Relation relation, std::vector<std::pair<uint64_t, uint64_t>>* out) const;
  // The pairs among base_'s objects (cached in base_ when not too many).
  const Indexed::Pairs* BasePairs(Relation relation) const;
  bool Masked(uint64_t object) const;
  // Calls fn(item) for every object other than `known` that may stand in
  // `relation` with it (a superset, from the indexes and the overlay).
  template <class Fn>
  void ForCandidates(Relation relation, const Item& known, bool known_is_first, Fn&& fn) const;

  // Cheap necessary condition of relation(a, b) on the boxes' bounds, checked
  // before the exact test (which transforms 8 corners).
  bool MayHold(Relation relation, const Eigen::AlignedBox3d& a, const Eigen::AlignedBox3d& b) const;
  // How far in_ContGeneric's margin can grow a box's bounds per world axis.
  double ContainmentGrow() const;

  std::shared_ptr<const Indexed> base_;
  // Objects changed since base_ was built, by object id, with their bounds.
  std::vector<Entry> extra_;
  std::vector<Eigen::AlignedBox3d> extra_bounds_;
  SpatialIndex extra_bounds_index_;  // over extra_bounds_
  SpatialIndex extra_center_index_;  // over extra_'s centres
  // Objects of base_ that were changed or removed (sorted): base_ is stale for them.
  std::vector<uint64_t> masked_;
  size_t size_ = 0;
  Semantics semantics_ = Semantics::kOriented;
  SpatialTolerances tol_;
};

}  // namespace somkb::geometry
