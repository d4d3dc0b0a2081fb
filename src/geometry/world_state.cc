// SPDX-License-Identifier: BSD-3-Clause
#include "somkb/geometry/world_state.h"

#include <algorithm>

namespace somkb::geometry {

std::shared_ptr<const WorldState> WorldState::Build(std::vector<Entry> entries,
                                                    Semantics semantics,
                                                    SpatialTolerances tol) {
  auto state = std::make_shared<WorldState>();
  std::sort(entries.begin(), entries.end(),
            [](const Entry& a, const Entry& b) { return a.object < b.object; });
  state->entries_ = std::move(entries);
  state->semantics_ = semantics;
  state->tol_ = tol;
  std::vector<Eigen::AlignedBox3d> bounds;
  std::vector<Eigen::AlignedBox3d> centers;
  bounds.reserve(state->entries_.size());
  centers.reserve(state->entries_.size());
  state->position_.reserve(state->entries_.size());
  for (uint32_t i = 0; i < state->entries_.size(); ++i) {
    const OrientedBox& box = state->entries_[i].box;
    state->position_[state->entries_[i].object] = i;
    bounds.push_back(box.Bounds(semantics));
    centers.emplace_back(box.center(), box.center());
  }
  state->bounds_index_.Build(bounds);
  state->bounds_ = std::move(bounds);
  state->center_index_.Build(centers);
  return state;
}

const OrientedBox* WorldState::Find(uint64_t object) const {
  auto it = position_.find(object);
  return it == position_.end() ? nullptr : &entries_[it->second].box;
}

bool WorldState::Holds(Relation relation, uint64_t a, uint64_t b) const {
  if (a == b) return false;
  const OrientedBox* ba = Find(a);
  const OrientedBox* bb = Find(b);
  return ba != nullptr && bb != nullptr && geometry::Holds(relation, *ba, *bb, semantics_, tol_);
}

double WorldState::ContainmentGrow() const {
  return tol_.containment_margin * 1.7320508075688772 + 1e-9;
}

bool WorldState::MayHold(Relation relation, uint32_t a, uint32_t b) const {
  if (relation != Relation::kInContGeneric) return true;
  // a inside b grown by the margin along b's own axes: b's grown box lies in
  // b's bounds grown by at most margin * sqrt(3) per world axis, and a's
  // bounds must fit in that.
  const double grow = ContainmentGrow();
  const Eigen::AlignedBox3d& inner = bounds_[a];
  const Eigen::AlignedBox3d& outer = bounds_[b];
  return (inner.min().array() >= outer.min().array() - grow).all() &&
         (inner.max().array() <= outer.max().array() + grow).all();
}

void WorldState::Candidates(Relation relation,
                            size_t known,
                            bool known_is_first,
                            std::vector<uint32_t>* scratch) const {
  if (relation == Relation::kInContGeneric) {
    // Exactly the boxes passing MayHold: the outers whose bounds contain the
    // inner's bounds shrunk by the grow, or the inners within the outer's
    // grown bounds.
    const double grow = ContainmentGrow();
    const Eigen::AlignedBox3d& b = bounds_[known];
    if (known_is_first) {
      bounds_index_.QueryContaining(b.min().array() + grow, b.max().array() - grow, scratch);
    } else {
      bounds_index_.QueryWithin(Eigen::AlignedBox3d(b.min().array() - grow, b.max().array() + grow),
                                scratch);
    }
    return;
  }
  const CandidateRegion region =
      CandidatesFor(relation, entries_[known].box, known_is_first, semantics_, tol_);
  (region.by_center ? center_index_ : bounds_index_).Query(region.region, scratch);
}

void WorldState::Related(Relation relation,
                         uint64_t known,
                         bool known_is_first,
                         std::vector<uint64_t>* out) const {
  auto it = position_.find(known);
  if (it == position_.end()) return;
  std::vector<uint32_t> candidates;
  Candidates(relation, it->second, known_is_first, &candidates);
  std::sort(candidates.begin(), candidates.end());
  const OrientedBox& kb = entries_[it->second].box;
  for (uint32_t c : candidates) {
    if (c == it->second) continue;
    if (!(known_is_first ? MayHold(relation, it->second, c) : MayHold(relation, c, it->second))) {
      continue;
    }
    const OrientedBox& other = entries_[c].box;
    const bool holds = known_is_first ? geometry::Holds(relation, kb, other, semantics_, tol_)
                                      : geometry::Holds(relation, other, kb, semantics_, tol_);
    if (holds) out->push_back(entries_[c].object);
  }
}

void WorldState::AllPairs(Relation relation,
                          std::vector<std::pair<uint64_t, uint64_t>>* out) const {
  std::vector<uint32_t> candidates;
  for (uint32_t a = 0; a < entries_.size(); ++a) {
    candidates.clear();
    Candidates(relation, a, /*known_is_first=*/true, &candidates);
    std::sort(candidates.begin(), candidates.end());
    for (uint32_t b : candidates) {
      if (b == a || !MayHold(relation, a, b)) continue;
      if (geometry::Holds(relation, entries_[a].box, entries_[b].box, semantics_, tol_)) {
        out->emplace_back(entries_[a].object, entries_[b].object);
      }
    }
  }
}

}  // namespace somkb::geometry
