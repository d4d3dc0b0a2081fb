// SPDX-License-Identifier: BSD-3-Clause
#include "store/index.h"

#include <limits>
#include <thread>

namespace somkb::store::internal {
namespace {

constexpr TermId kMax = std::numeric_limits<TermId>::max();

void SortOrders(Segment* seg) {
  for (int o = 1; o < 3; ++o) {
    auto order = static_cast<Order>(o);
    seg->add[o].resize(seg->add[kSpo].size());
    std::transform(seg->add[kSpo].begin(), seg->add[kSpo].end(), seg->add[o].begin(),
                   [order](const Key& k) { return Permute(order, k); });
    seg->del[o].resize(seg->del[kSpo].size());
    std::transform(seg->del[kSpo].begin(), seg->del[kSpo].end(), seg->del[o].begin(),
                   [order](const Key& k) { return Permute(order, k); });
  }
  // Big segments sort their two extra orders on two threads (2 cores here).
  if (seg->add[kPos].size() > (1u << 16)) {
    std::thread t([seg] { std::sort(seg->add[kPos].begin(), seg->add[kPos].end()); });
    std::sort(seg->add[kOsp].begin(), seg->add[kOsp].end());
    t.join();
  } else {
    std::sort(seg->add[kPos].begin(), seg->add[kPos].end());
    std::sort(seg->add[kOsp].begin(), seg->add[kOsp].end());
  }
  std::sort(seg->del[kPos].begin(), seg->del[kPos].end());
  std::sort(seg->del[kOsp].begin(), seg->del[kOsp].end());
}

// The base's triples in one order with `dels` removed and `adds` merged in
// (all three sorted in that order; adds and base are disjoint).
std::vector<Key> MergeOrder(const std::vector<Key>& base,
                            const std::vector<Key>& adds,
                            const std::vector<Key>& dels) {
  std::vector<Key> out;
  out.reserve(base.size() + adds.size() - std::min(base.size() + adds.size(), dels.size()));
  auto b = base.begin(), a = adds.begin(), d = dels.begin();
  while (b != base.end() || a != adds.end()) {
    bool take_base = a == adds.end() || (b != base.end() && *b < *a);
    if (take_base) {
      while (d != dels.end() && *d < *b) ++d;
      if (d == dels.end() || !(*d == *b)) out.push_back(*b);
      ++b;
    } else {
      out.push_back(*a);
      ++a;
    }
  }
  return out;
}

// Net effect of segments [1, n) relative to the base, as (adds, dels) in SPO.
void NetDelta(const GraphIndex& gi, std::vector<Key>* adds, std::vector<Key>* dels) {
  struct Op {
    Key k;
    std::uint32_t seq;
    bool add;
  };
  std::vector<Op> ops;
  for (std::size_t i = 1; i < gi.segments.size(); ++i) {
    for (const Key& k : gi.segments[i]->add[kSpo])
      ops.push_back({k, static_cast<std::uint32_t>(i), true});
    for (const Key& k : gi.segments[i]->del[kSpo])
      ops.push_back({k, static_cast<std::uint32_t>(i), false});
  }
  std::sort(ops.begin(), ops.end(),
            [](const Op& x, const Op& y) { return x.k < y.k || (x.k == y.k && x.seq < y.seq); });
  const auto& base = gi.segments[0]->add[kSpo];
  for (std::size_t i = 0; i < ops.size(); ++i) {
    if (i + 1 < ops.size() && ops[i + 1].k == ops[i].k) continue;  // keep the last op
    bool in_base = ContainsKey(base, ops[i].k);
    if (ops[i].add && !in_base) adds->push_back(ops[i].k);
    if (!ops[i].add && in_base) dels->push_back(ops[i].k);
  }
}

}  // namespace

Plan PlanFor(const QuadPattern& q) {
  const bool s = q.s != kAny, p = q.p != kAny, o = q.o != kAny;
  auto lo_hi = [](Order order, TermId a, TermId b, TermId c, int bound) {
    Plan plan{order, {a, b, c}, {a, b, c}};
    if (bound < 3) plan.lo.c = 0, plan.hi.c = kMax;
    if (bound < 2) plan.lo.b = 0, plan.hi.b = kMax;
    if (bound < 1) plan.lo.a = 0, plan.hi.a = kMax;
    return plan;
  };
  if (s && p && o) return lo_hi(kSpo, q.s, q.p, q.o, 3);
  if (s && p) return lo_hi(kSpo, q.s, q.p, 0, 2);
  if (s && o) return lo_hi(kOsp, q.o, q.s, 0, 2);
  if (s) return lo_hi(kSpo, q.s, 0, 0, 1);
  if (p && o) return lo_hi(kPos, q.p, q.o, 0, 2);
  if (p) return lo_hi(kPos, q.p, 0, 0, 1);
  if (o) return lo_hi(kOsp, q.o, 0, 0, 1);
  return lo_hi(kSpo, 0, 0, 0, 0);
}

bool GraphContains(const GraphIndex& gi, const Key& spo) {
  for (std::size_t i = gi.segments.size(); i-- > 0;) {
    const Segment& seg = *gi.segments[i];
    if (!seg.del[kSpo].empty() && ContainsKey(seg.del[kSpo], spo)) return false;
    if (ContainsKey(seg.add[kSpo], spo)) return true;
  }
  return false;
}

std::uint64_t GraphCount(const GraphIndex& gi, const Plan& plan) {
  std::int64_t n = 0;
  for (const auto& seg : gi.segments) {
    auto [a0, a1] = Range(seg->add[plan.order], plan);
    n += a1 - a0;
    if (!seg->del[plan.order].empty()) {
      auto [d0, d1] = Range(seg->del[plan.order], plan);
      n -= d1 - d0;
    }
  }
  return static_cast<std::uint64_t>(n);
}

std::shared_ptr<const Segment> BuildSegment(std::vector<Key> adds_spo, std::vector<Key> dels_spo) {
  auto seg = std::make_shared<Segment>();
  seg->add[kSpo] = std::move(adds_spo);
  seg->del[kSpo] = std::move(dels_spo);
  seg->add[kSpo].shrink_to_fit();  // vectors grown by push_back may hold up to 2x
  seg->del[kSpo].shrink_to_fit();
  SortOrders(seg.get());
  return seg;
}

std::shared_ptr<const GraphIndex> ApplyToGraph(const std::shared_ptr<const GraphIndex>& old,
                                               TermId graph,
                                               std::vector<Key> adds,
                                               std::vector<Key> dels,
                                               int max_deltas) {
  std::uint64_t old_count = old ? old->count : 0;
  std::uint64_t count = old_count + adds.size() - dels.size();
  if (count == 0) return nullptr;
  auto gi = std::make_shared<GraphIndex>();
  gi->graph = graph;
  gi->count = count;
  if (old_count == 0) {  // dels must be empty: nothing was visible
    gi->segments.push_back(BuildSegment(std::move(adds), {}));
    return gi;
  }
  gi->segments = old->segments;
  std::size_t base_size = gi->segments[0]->add[kSpo].size();
  gi->segments.push_back(BuildSegment(std::move(adds), std::move(dels)));
  std::size_t delta_size = 0;
  for (std::size_t i = 1; i < gi->segments.size(); ++i) {
    delta_size += gi->segments[i]->add[kSpo].size() + gi->segments[i]->del[kSpo].size();
  }
  const bool too_many = static_cast<int>(gi->segments.size()) - 1 > max_deltas;
  const bool too_big = delta_size * 8 > base_size;
  if (!too_many && !too_big) return gi;

  std::vector<Key> net_adds, net_dels;
  NetDelta(*gi, &net_adds, &net_dels);
  if (too_big) {  // fold everything into a new base
    auto base = std::make_shared<Segment>();
    const Segment& ob = *gi->segments[0];
    for (int o = 0; o < 3; ++o) {
      auto order = static_cast<Order>(o);
      std::vector<Key> a(net_adds.size()), d(net_dels.size());
      std::transform(net_adds.begin(), net_adds.end(), a.begin(),
                     [order](const Key& k) { return Permute(order, k); });
      std::transform(net_dels.begin(), net_dels.end(), d.begin(),
                     [order](const Key& k) { return Permute(order, k); });
      std::sort(a.begin(), a.end());
      std::sort(d.begin(), d.end());
      base->add[o] = MergeOrder(ob.add[o], a, d);
    }
    gi->segments = {std::move(base)};
  } else {  // fold the deltas into one
    auto b = gi->segments[0];
    gi->segments = {b, BuildSegment(std::move(net_adds), std::move(net_dels))};
  }
  return gi;
}

}  // namespace somkb::store::internal
