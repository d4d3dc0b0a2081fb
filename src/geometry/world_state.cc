// SPDX-License-Identifier: BSD-3-Clause
#include "somkb/geometry/world_state.h"

#include <algorithm>
#include <cmath>
#include <map>

namespace somkb::geometry {
namespace {

bool ByObject(const WorldState::Entry& a, const WorldState::Entry& b) {
  return a.object < b.object;
}

}  // namespace

std::shared_ptr<const WorldState> WorldState::Build(std::vector<Entry> entries,
                                                    Semantics semantics,
                                                    SpatialTolerances tol) {
  auto state = std::make_shared<WorldState>();
  auto base = std::make_shared<Indexed>();
  std::sort(entries.begin(), entries.end(), ByObject);
  base->entries = std::move(entries);
  std::vector<Eigen::AlignedBox3d> bounds;
  std::vector<Eigen::AlignedBox3d> centers;
  bounds.reserve(base->entries.size());
  centers.reserve(base->entries.size());
  base->position.reserve(base->entries.size());
  for (uint32_t i = 0; i < base->entries.size(); ++i) {
    const OrientedBox& box = base->entries[i].box;
    base->position[base->entries[i].object] = i;
    bounds.push_back(box.Bounds(semantics));
    centers.emplace_back(box.center(), box.center());
  }
  base->bounds_index.Build(bounds);
  base->bounds = std::move(bounds);
  base->center_index.Build(centers);
  state->size_ = base->entries.size();
  state->base_ = std::move(base);
  state->semantics_ = semantics;
  state->tol_ = tol;
  return state;
}

size_t WorldState::OverlayLimit() const {
  const double n = static_cast<double>(base_ ? base_->entries.size() : 0);
  return std::clamp<size_t>(static_cast<size_t>(2.0 * std::sqrt(n)), 64, 1024);
}

std::shared_ptr<const WorldState> WorldState::Update(const std::vector<Change>& changes) const {
  // The overlay after the changes: object -> box (nullopt: removed).
  std::map<uint64_t, std::optional<OrientedBox>> overlay;
  for (const Entry& e : extra_) overlay[e.object] = e.box;
  for (const Change& c : changes) overlay[c.object] = c.box;
  std::vector<uint64_t> masked = masked_;
  for (const Change& c : changes) {
    if (base_->position.count(c.object) != 0) masked.push_back(c.object);
  }
  std::sort(masked.begin(), masked.end());
  masked.erase(std::unique(masked.begin(), masked.end()), masked.end());
  size_t present = 0;
  for (const auto& [object, box] : overlay) present += box.has_value() ? 1 : 0;
  if (overlay.size() > OverlayLimit()) {
    // Index afresh: what the overlay says, and the base objects it does not mask.
    std::vector<Entry> all;
    all.reserve(base_->entries.size() + present);
    for (const Entry& e : base_->entries) {
      if (!std::binary_search(masked.begin(), masked.end(), e.object)) all.push_back(e);
    }
    for (const auto& [object, box] : overlay) {
      if (box) all.push_back({object, *box});
    }
    return Build(std::move(all), semantics_, tol_);
  }
  auto state = std::make_shared<WorldState>();
  state->base_ = base_;
  state->semantics_ = semantics_;
  state->tol_ = tol_;
  state->masked_ = std::move(masked);
  state->extra_.reserve(present);
  state->extra_bounds_.reserve(present);
  for (const auto& [object, box] : overlay) {
    if (!box) continue;
    state->extra_.push_back({object, *box});
    state->extra_bounds_.push_back(box->Bounds(semantics_));
  }
  state->size_ = base_->entries.size() - state->masked_.size() + state->extra_.size();
  // Small indexes of their own keep the overlay's candidates output-sensitive
  // too (all pairs would otherwise test every overlay box for every object).
  std::vector<Eigen::AlignedBox3d> centers;
  centers.reserve(state->extra_.size());
  for (const Entry& e : state->extra_) centers.emplace_back(e.box.center(), e.box.center());
  state->extra_bounds_index_.Build(state->extra_bounds_);
  state->extra_center_index_.Build(centers);
  return state;
}

bool WorldState::Masked(uint64_t object) const {
  return !masked_.empty() && std::binary_search(masked_.begin(), masked_.end(), object);
}

std::optional<WorldState::Item> WorldState::Lookup(uint64_t object) const {
  if (!extra_.empty()) {
    auto it = std::lower_bound(extra_.begin(), extra_.end(), object,
                               [](const Entry& e, uint64_t o) { return e.object < o; });
    if (it != extra_.end() && it->object == object) {
      return Item{&*it, &extra_bounds_[static_cast<size_t>(it - extra_.begin())]};
    }
  }
  if (Masked(object)) return std::nullopt;
  auto it = base_->position.find(object);
  if (it == base_->position.end()) return std::nullopt;
  return Item{&base_->entries[it->second], &base_->bounds[it->second]};
}

const OrientedBox* WorldState::Find(uint64_t object) const {
  auto item = Lookup(object);
  return item ? &item->entry->box : nullptr;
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

bool WorldState::MayHold(Relation relation,
                         const Eigen::AlignedBox3d& inner,
                         const Eigen::AlignedBox3d& outer) const {
  if (relation != Relation::kInContGeneric) return true;
  // a inside b grown by the margin along b's own axes: b's grown box lies in
  // b's bounds grown by at most margin * sqrt(3) per world axis, and a's
  // bounds must fit in that.
  const double grow = ContainmentGrow();
  return (inner.min().array() >= outer.min().array() - grow).all() &&
         (inner.max().array() <= outer.max().array() + grow).all();
}

template <class Fn>
void WorldState::ForCandidates(Relation relation,
                               const Item& known,
                               bool known_is_first,
                               Fn&& fn) const {
  // The same index query on the base and on the overlay's own small indexes.
  auto query = [&](const SpatialIndex& bounds_index, const SpatialIndex& center_index,
                   std::vector<uint32_t>* hits) {
    if (relation == Relation::kInContGeneric) {
      // Exactly the boxes passing MayHold: the outers whose bounds contain the
      // inner's bounds shrunk by the grow, or the inners within the outer's
      // grown bounds.
      const double grow = ContainmentGrow();
      const Eigen::AlignedBox3d& b = *known.bounds;
      if (known_is_first) {
        bounds_index.QueryContaining(b.min().array() + grow, b.max().array() - grow, hits);
      } else {
        bounds_index.QueryWithin(
            Eigen::AlignedBox3d(b.min().array() - grow, b.max().array() + grow), hits);
      }
      return;
    }
    CandidateRegion region =
        CandidatesFor(relation, known.entry->box, known_is_first, semantics_, tol_);
    // The exact tests compare differences (|a.x - b.x| <= dx), the region
    // shifted bounds (b.x <= a.x + dx): rounded apart by an ulp, a pair at
    // the limit was found from one side and not from the other (all pairs
    // from the overlay's side differed from a scan). A sliver more makes the
    // region a true superset; the exact test decides.
    constexpr double kSlack = 1e-9;
    region.region.min().array() -= kSlack;
    region.region.max().array() += kSlack;
    (region.by_center ? center_index : bounds_index).Query(region.region, hits);
  };
  std::vector<uint32_t> hits;
  query(base_->bounds_index, base_->center_index, &hits);
  for (uint32_t i : hits) {
    const Entry& e = base_->entries[i];
    if (e.object == known.entry->object || Masked(e.object)) continue;
    fn(Item{&e, &base_->bounds[i]});
  }
  if (extra_.empty()) return;
  hits.clear();
  query(extra_bounds_index_, extra_center_index_, &hits);
  for (uint32_t i : hits) {
    const Entry& e = extra_[i];
    if (e.object != known.entry->object) fn(Item{&e, &extra_bounds_[i]});
  }
}

void WorldState::Related(Relation relation,
                         uint64_t known,
                         bool known_is_first,
                         std::vector<uint64_t>* out) const {
  auto item = Lookup(known);
  if (!item) return;
  const size_t first = out->size();
  const OrientedBox& kb = item->entry->box;
  ForCandidates(relation, *item, known_is_first, [&](const Item& c) {
    if (!(known_is_first ? MayHold(relation, *item->bounds, *c.bounds)
                         : MayHold(relation, *c.bounds, *item->bounds))) {
      return;
    }
    const OrientedBox& other = c.entry->box;
    const bool holds = known_is_first ? geometry::Holds(relation, kb, other, semantics_, tol_)
                                      : geometry::Holds(relation, other, kb, semantics_, tol_);
    if (holds) out->push_back(c.entry->object);
  });
  std::sort(out->begin() + static_cast<std::ptrdiff_t>(first), out->end());
}

std::vector<WorldState::Entry> WorldState::Entries() const {
  std::vector<Entry> all;
  all.reserve(size_);
  for (const Entry& e : base_->entries) {
    if (!Masked(e.object)) all.push_back(e);
  }
  all.insert(all.end(), extra_.begin(), extra_.end());
  std::sort(all.begin(), all.end(), ByObject);
  return all;
}

const WorldState::Indexed::Pairs* WorldState::BasePairs(Relation relation) const {
  const size_t r = static_cast<size_t>(relation);
  std::call_once(base_->pairs_once[r], [&] {
    WorldState plain;  // base_ alone: no overlay, nothing masked
    plain.base_ = base_;
    plain.size_ = base_->entries.size();
    plain.semantics_ = semantics_;
    plain.tol_ = tol_;
    auto pairs = std::make_unique<Indexed::Pairs>();
    plain.ScanPairs(relation, pairs.get());
    // Relations as loose as in_front_of can hold for most pairs: keeping
    // those would cost more memory than scanning again.
    if (pairs->size() <= std::max<size_t>(100'000, 8 * base_->entries.size())) {
      base_->pairs[r] = std::move(pairs);
    }
  });
  return base_->pairs[r].get();
}

void WorldState::AllPairs(Relation relation,
                          std::vector<std::pair<uint64_t, uint64_t>>* out) const {
  const Indexed::Pairs* base_pairs = BasePairs(relation);
  if (base_pairs == nullptr) {
    ScanPairs(relation, out);
    return;
  }
  const size_t first = out->size();
  for (const auto& [a, b] : *base_pairs) {
    if (!Masked(a) && !Masked(b)) out->emplace_back(a, b);
  }
  // The pairs with an overlay object: as first from its own query, as
  // second from the query of every first that is not in the overlay too.
  std::vector<uint64_t> related;
  for (const Entry& x : extra_) {
    related.clear();
    Related(relation, x.object, /*known_is_first=*/true, &related);
    for (uint64_t b : related) out->emplace_back(x.object, b);
    related.clear();
    Related(relation, x.object, /*known_is_first=*/false, &related);
    for (uint64_t a : related) {
      auto it = std::lower_bound(extra_.begin(), extra_.end(), a,
                                 [](const Entry& e, uint64_t o) { return e.object < o; });
      const bool in_overlay = it != extra_.end() && it->object == a;
      if (!in_overlay) out->emplace_back(a, x.object);
    }
  }
  std::sort(out->begin() + static_cast<std::ptrdiff_t>(first), out->end());
}

void WorldState::ScanPairs(Relation relation,
                           std::vector<std::pair<uint64_t, uint64_t>>* out) const {
  const size_t first = out->size();
  auto from = [&](const Item& a) {
    ForCandidates(relation, a, /*known_is_first=*/true, [&](const Item& b) {
      if (!MayHold(relation, *a.bounds, *b.bounds)) return;
      if (geometry::Holds(relation, a.entry->box, b.entry->box, semantics_, tol_)) {
        out->emplace_back(a.entry->object, b.entry->object);
      }
    });
  };
  for (uint32_t i = 0; i < base_->entries.size(); ++i) {
    if (!Masked(base_->entries[i].object)) from(Item{&base_->entries[i], &base_->bounds[i]});
  }
  for (size_t i = 0; i < extra_.size(); ++i) from(Item{&extra_[i], &extra_bounds_[i]});
  std::sort(out->begin() + static_cast<std::ptrdiff_t>(first), out->end());
}

}  // namespace somkb::geometry
