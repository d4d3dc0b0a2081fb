// SPDX-License-Identifier: BSD-3-Clause
//
// In-memory quad indexes. Each graph has a GraphIndex: a list of immutable
// Segments shared by every Snapshot that shows them. Segment 0 is the base;
// later ones are the deltas of recent commits. A segment holds its added
// triples sorted in three orders (SPO, POS, OSP), so any binding pattern of
// (s, p, o) is a prefix range in one of them, and its removed triples
// (tombstones) in the same three orders.
//
// Invariants: (1) a commit records only real changes against the state it
// starts from: an add of a triple not visible then, a removal of a triple
// visible then; (2) hence a triple added in segment i is visible iff no
// segment j > i removes it, and a graph's count is the sum of adds minus the
// sum of removals; (3) the base has no removals.
#pragma once

#include <algorithm>
#include <array>
#include <compare>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "somkb/store/quad.h"
#include "somkb/store/snapshot.h"
#include "store/dictionary.h"

namespace somkb::store::internal {

// A triple in one of the index orders: (a, b, c) = (s,p,o), (p,o,s) or (o,s,p).
struct Key {
  TermId a, b, c;
  friend bool operator==(const Key&, const Key&) = default;
  friend auto operator<=>(const Key& x, const Key& y) = default;
};

enum Order : int { kSpo = 0, kPos = 1, kOsp = 2 };

inline Key MakeKey(Order order, TermId s, TermId p, TermId o) {
  switch (order) {
    case kSpo:
      return Key{s, p, o};
    case kPos:
      return Key{p, o, s};
    default:
      return Key{o, s, p};
  }
}
inline Key Permute(Order to, const Key& spo) { return MakeKey(to, spo.a, spo.b, spo.c); }
inline Key ToSpo(Order from, const Key& k) {
  switch (from) {
    case kSpo:
      return k;
    case kPos:
      return Key{k.c, k.a, k.b};
    default:
      return Key{k.b, k.c, k.a};
  }
}

struct Segment {
  std::array<std::vector<Key>, 3> add;
  std::array<std::vector<Key>, 3> del;
  std::size_t memory_bytes() const {
    std::size_t n = 0;
    for (const auto& v : add) n += v.capacity() * sizeof(Key);
    for (const auto& v : del) n += v.capacity() * sizeof(Key);
    return n;
  }
};

struct GraphIndex {
  TermId graph = kAny;
  std::vector<std::shared_ptr<const Segment>> segments;  // [0] is the base
  std::uint64_t count = 0;
};

struct SnapshotState {
  std::shared_ptr<const Dictionary> dict;
  std::vector<std::shared_ptr<const GraphIndex>> graphs;  // sorted by graph id, none empty
  std::shared_ptr<const std::map<std::string, std::string>> rules;
  std::shared_ptr<const std::map<std::string, std::string>> meta;
  std::uint64_t version = 0;
  // What the commit that made this version changed (null: not known).
  std::shared_ptr<const store::CommitDelta> delta;
  // The deltas published before `delta`, newest first (at most
  // Snapshot::kKeptDeltas; none past a version whose delta is not known).
  std::vector<std::shared_ptr<const store::CommitDelta>> earlier;
  std::uint64_t size = 0;
  std::uint32_t term_count = 0;
};

// How a pattern maps onto one index: [lo, hi] inclusive bounds in `order`.
struct Plan {
  Order order;
  Key lo, hi;
};
Plan PlanFor(const QuadPattern& pattern);

inline std::pair<const Key*, const Key*> Range(const std::vector<Key>& v, const Plan& plan) {
  const Key* first = std::lower_bound(v.data(), v.data() + v.size(), plan.lo);
  const Key* last = std::upper_bound(first, v.data() + v.size(), plan.hi);
  return {first, last};
}

inline bool ContainsKey(const std::vector<Key>& v, const Key& k) {
  return std::binary_search(v.begin(), v.end(), k);
}

// True when segment j > i of `gi` removes `spo`.
inline bool RemovedAfter(const GraphIndex& gi, std::size_t i, const Key& spo) {
  for (std::size_t j = i + 1; j < gi.segments.size(); ++j) {
    const auto& del = gi.segments[j]->del[kSpo];
    if (!del.empty() && ContainsKey(del, spo)) return true;
  }
  return false;
}

bool GraphContains(const GraphIndex& gi, const Key& spo);
std::uint64_t GraphCount(const GraphIndex& gi, const Plan& plan);

// Calls fn(s, p, o) for each visible match in `gi`; stops when fn returns false
// (then returns false).
template <typename Fn>
bool ScanGraph(const GraphIndex& gi, const Plan& plan, Fn&& fn) {
  const std::size_t n = gi.segments.size();
  // Removals are rare; skip the per-result check when no later segment has any.
  std::size_t last_del = 0;
  for (std::size_t j = 1; j < n; ++j)
    if (!gi.segments[j]->del[kSpo].empty()) last_del = j;
  for (std::size_t i = 0; i < n; ++i) {
    auto [first, last] = Range(gi.segments[i]->add[plan.order], plan);
    const bool check = i < last_del;
    for (const Key* k = first; k != last; ++k) {
      Key spo = ToSpo(plan.order, *k);
      if (check && RemovedAfter(gi, i, spo)) continue;
      if (!fn(spo.a, spo.b, spo.c)) return false;
    }
  }
  return true;
}

// A segment from SPO-sorted unique adds and removals (sorts the other orders).
std::shared_ptr<const Segment> BuildSegment(std::vector<Key> adds_spo, std::vector<Key> dels_spo);

// The graph after applying `adds` (not visible before) and `dels` (visible
// before), both sorted SPO and unique. Merges deltas as needed; null when the
// graph ends up empty.
std::shared_ptr<const GraphIndex> ApplyToGraph(const std::shared_ptr<const GraphIndex>& old,
                                               TermId graph,
                                               std::vector<Key> adds,
                                               std::vector<Key> dels,
                                               int max_deltas);

}  // namespace somkb::store::internal
