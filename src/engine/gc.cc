// SPDX-License-Identifier: BSD-3-Clause
//
// Sliding mark-compact garbage collection of the query heap. Runs only
// between goals (see machine.h for the roots). Live cells keep their order,
// so choicepoint heap marks become the number of live cells below them.
#include <bit>
#include <chrono>

#include "engine/machine.h"

namespace somkb::engine::internal {

void Machine::Collect() {
  const size_t n = heap_.size();
  std::vector<uint64_t> bits((n + 63) / 64 + 1, 0);
  std::vector<uint64_t> stack;
  auto marked = [&](uint64_t i) { return (bits[i >> 6] >> (i & 63)) & 1; };
  auto mark = [&](uint64_t i) {
    if (i >= n || marked(i)) return;
    bits[i >> 6] |= uint64_t{1} << (i & 63);
    stack.push_back(i);
  };
  auto mark_block = [&](uint64_t start, uint64_t len) {
    for (uint64_t j = start; j < start + len && j < n; ++j) mark(j);
  };
  auto visit = [&](const Cell& c) {
    switch (c.tag) {
      case kRef:
        if (c.value < n && heap_[c.value].tag == kFrame) {
          mark_block(c.value, heap_[c.value].aux);
        } else {
          mark(c.value);
        }
        break;
      case kStr:
        if (c.value < n) mark_block(c.value, 1 + uint64_t{heap_[c.value].aux});
        break;
      case kString:
        if (c.value < n) mark_block(c.value, StringBlockSize(heap_[c.value].aux));
        break;
      default:
        break;
    }
  };
  // Marking millions of live cells takes long on a loaded machine; it only
  // sets bits aside, so it can stop for the query's deadline or cancel
  // (not for memory: collecting is how the heap gets back under budget).
  uint64_t visited = 0;
  auto poll = [&](bool now = false) {
    if ((++visited & 0xFFFF) != 0 && !now) return;
    if (options_.limits.cancel != nullptr &&
        options_.limits.cancel->load(std::memory_order_relaxed))
      ThrowResource(Atoms().cancelled);
    if (has_deadline_ && std::chrono::steady_clock::now() > deadline_) ThrowResource(Atoms().time);
  };
  auto drain = [&] {
    while (!stack.empty()) {
      poll();
      uint64_t i = stack.back();
      stack.pop_back();
      visit(heap_[i]);
    }
  };
  auto root_index = [&](uint64_t i) {
    if (i != kNone && i < n) visit(MakeRef(i));
  };

  heap_[0].tag == kAtom ? mark(0) : void();
  root_index(cont_);
  if (pend_clause_ != nullptr) root_index(pend_env_);
  for (const ChoicePoint& cp : cps_) {
    root_index(cp.cont);
    root_index(cp.args);
    if (cp.kind == CpKind::kGoal) visit(cp.goal);
  }
  for (uint64_t v : query_vars_) root_index(v);
  for (const auto& [name, idx] : bglobals_) root_index(idx);
  drain();
  // Trailed cells that are live keep their old values alive.
  std::vector<bool> done(trail_.size(), false);
  bool changed = true;
  while (changed) {
    changed = false;
    for (size_t k = 0; k < trail_.size(); ++k) {
      if (!done[k] && trail_[k].index < n && marked(trail_[k].index)) {
        done[k] = true;
        visit(trail_[k].old);
        drain();
        changed = true;
      }
    }
  }

  // The last point to stop: from here on the heap is rewritten.
  poll(true);
  std::vector<uint64_t> prefix(bits.size(), 0);
  uint64_t acc = 0;
  for (size_t w = 0; w < bits.size(); ++w) {
    prefix[w] = acc;
    acc += static_cast<uint64_t>(std::popcount(bits[w]));
  }
  auto rank = [&](uint64_t i) -> uint64_t {
    if (i >= n) return acc;
    uint64_t w = i >> 6;
    uint64_t below = bits[w] & ((uint64_t{1} << (i & 63)) - 1);
    return prefix[w] + static_cast<uint64_t>(std::popcount(below));
  };
  auto forward = [&](Cell& c) {
    if (c.tag == kRef || c.tag == kStr || c.tag == kString) c.value = rank(c.value);
  };
  auto forward_index = [&](uint64_t& i) {
    if (i != kNone) i = rank(i);
  };

  // Trail: keep entries of live cells; remap choicepoint trail marks.
  std::vector<uint64_t> trail_rank(trail_.size() + 1, 0);
  size_t kept = 0;
  for (size_t k = 0; k < trail_.size(); ++k) {
    trail_rank[k] = kept;
    if (trail_[k].index < n && marked(trail_[k].index)) {
      TrailEntry e = trail_[k];
      e.index = rank(e.index);
      forward(e.old);
      trail_[kept++] = e;
    }
  }
  trail_rank[trail_.size()] = kept;
  for (ChoicePoint& cp : cps_) {
    cp.trail_top = trail_rank[cp.trail_top < trail_.size() ? cp.trail_top : trail_.size()];
    cp.heap_top = rank(cp.heap_top);
    forward_index(cp.cont);
    forward_index(cp.args);
    if (cp.kind == CpKind::kGoal) forward(cp.goal);
  }
  trail_.resize(kept);
  forward_index(cont_);
  if (pend_clause_ != nullptr) forward_index(pend_env_);
  for (uint64_t& v : query_vars_) v = rank(v);
  for (auto& [name, idx] : bglobals_) idx = rank(idx);

  // Slide. Most of a collected heap is garbage: visit only the set bits, a
  // word at a time; a live cell's new index is the count of live cells below.
  uint64_t dst = 0;
  for (size_t w = 0; w < bits.size(); ++w) {
    for (uint64_t b = bits[w]; b != 0; b &= b - 1) {
      const uint64_t i = (uint64_t{w} << 6) + static_cast<uint64_t>(std::countr_zero(b));
      if (i >= n) break;
      Cell c = heap_[i];
      forward(c);
      heap_[dst++] = c;
    }
  }
  heap_.resize(acc);
  ++gc_runs_;
  gc_threshold_ = std::max<size_t>(size_t{1} << 20, acc * 3);
  if (heap_.capacity() > 4 * gc_threshold_) heap_.shrink_to_fit();
}

}  // namespace somkb::engine::internal
