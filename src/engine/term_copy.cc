// SPDX-License-Identifier: BSD-3-Clause
#include "engine/term_copy.h"

#include <algorithm>
#include <cstring>
#include <unordered_set>

namespace somkb::engine::internal {

namespace {

struct CopyItem {
  Cell c;
  uint64_t slot;
};

// Scratch reused by every copy on this thread: findall, tabling and assert
// copy millions of small terms, and a fresh stack and variable map per copy
// were most of their cost. A copy never starts another one.
struct CopyScratch {
  std::vector<CopyItem> stack;
  std::vector<std::pair<uint64_t, uint64_t>> few_vars;  // src -> dst, while few
};
thread_local CopyScratch tls_copy;

constexpr size_t kFewVars = 16;

// Cells copied between two polls of the query's limits.
constexpr uint64_t kPollCells = uint64_t{1} << 16;

thread_local LimitPoll tls_poll;

void Poll() {
  if (tls_poll.fn != nullptr) tls_poll.fn(tls_poll.ctx);
}

}  // namespace

Cell CopyTermInto(const Store& src,
                  Cell t,
                  Store& dst,
                  std::unordered_map<uint64_t, uint64_t>* var_map) {
  t = Deref(src, t);
  if (t.tag != kRef && t.tag != kStr && t.tag != kString) return t;
  // A variable map: the caller's, else a short list that moves to a hash map
  // when the term has many variables.
  std::unordered_map<uint64_t, uint64_t> many;
  std::vector<std::pair<uint64_t, uint64_t>>& few = tls_copy.few_vars;
  few.clear();
  std::unordered_map<uint64_t, uint64_t>* vars = var_map;
  std::vector<CopyItem>& stack = tls_copy.stack;
  stack.clear();
  auto copy_var = [&](uint64_t v) -> Cell {
    if (vars == nullptr) {
      for (const auto& [from, to] : few) {
        if (from == v) return MakeRef(to);
      }
      if (few.size() < kFewVars) {
        const uint64_t idx = dst.size();
        dst.push_back(MakeRef(idx));
        few.emplace_back(v, idx);
        return MakeRef(idx);
      }
      many.insert(few.begin(), few.end());
      vars = &many;
    }
    auto it = vars->find(v);
    if (it != vars->end()) return MakeRef(it->second);
    const uint64_t idx = dst.size();
    dst.push_back(MakeRef(idx));
    vars->emplace(v, idx);
    return MakeRef(idx);
  };
  // A copy of a tree makes fewer cells than `src` holds. Past that, the term
  // is cyclic (or shares much): the copy starts again, copying each compound
  // term once and sharing it, so a cyclic term gets a cyclic copy.
  const uint64_t dst_start = dst.size();
  uint64_t next_poll = dst_start + kPollCells;
  const uint64_t share_after = dst_start + src.size() + 64;
  bool share = false;
  bool restart = false;
  std::unordered_map<uint64_t, uint64_t> shared;  // src compound -> dst compound
  auto copy_one = [&](Cell c) -> Cell {
    c = Deref(src, c);
    switch (c.tag) {
      case kRef:
        return copy_var(c.value);
      case kStr: {
        const Cell f = src[c.value];
        if (dst.size() >= next_poll) {
          next_poll = dst.size() + kPollCells;
          Poll();
        }
        if (!share && dst.size() >= share_after) {
          restart = true;
          return Cell{};
        }
        if (share) {
          auto it = shared.find(c.value);
          if (it != shared.end()) return MakeStrCell(it->second);
        }
        const uint64_t base = dst.Grow(1 + f.aux);
        if (share) shared.emplace(c.value, base);
        dst[base] = f;
        for (uint32_t i = f.aux; i-- > 0;) {
          const Cell a = src[c.value + 1 + i];
          // Atomic arguments are copied at once; the rest later.
          if (a.tag == kAtom || a.tag == kInt || a.tag == kFloat) {
            dst[base + 1 + i] = a;
          } else {
            dst[base + 1 + i] = Cell{};
            stack.push_back({a, base + 1 + i});
          }
        }
        return MakeStrCell(base);
      }
      case kString: {
        const Cell h = src[c.value];
        const size_t n = StringBlockSize(h.aux);
        const uint64_t base = dst.Grow(n);
        for (size_t i = 0; i < n; ++i) dst[base + i] = src[c.value + i];
        return Cell{base, 0, kString};
      }
      default:
        return c;
    }
  };
  while (true) {
    Cell root = copy_one(t);
    while (!stack.empty() && !restart) {
      CopyItem it = stack.back();
      stack.pop_back();
      Cell c = copy_one(it.c);
      dst[it.slot] = c;
    }
    if (!restart) return root;
    // Again from the start, in sharing mode.
    restart = false;
    share = true;
    dst.resize(dst_start);
    stack.clear();
    few.clear();
    many.clear();
    vars = var_map;
    if (var_map != nullptr)
      std::erase_if(*var_map, [&](const auto& e) { return e.second >= dst_start; });
  }
}

void TermVariables(const Store& s, Cell t, std::vector<uint64_t>& out) {
  std::unordered_set<uint64_t> seen;
  // As in CopyTermInto: past as many compounds as the store has cells, the
  // term is cyclic or shares much, and each compound is entered once.
  std::unordered_set<uint64_t> entered;
  uint64_t compounds = 0;
  const uint64_t remember_after = s.size() + 64;
  std::vector<Cell> stack{t};
  while (!stack.empty()) {
    Cell c = Deref(s, stack.back());
    stack.pop_back();
    if (c.tag == kRef) {
      if (seen.insert(c.value).second) out.push_back(c.value);
    } else if (c.tag == kStr) {
      if (++compounds > remember_after && !entered.insert(c.value).second) continue;
      if ((compounds & (kPollCells - 1)) == 0) Poll();
      uint32_t n = s[c.value].aux;
      for (uint32_t i = n; i-- > 0;) stack.push_back(s[c.value + 1 + i]);
    }
  }
}

namespace {

// Depth-first walk over the distinct compound terms of t. Calls
// on_back_edge(addr) for each compound reached again while it is still being
// walked (the term contains itself there).
template <typename Fn>
void WalkCompounds(const Store& s, Cell t, Fn on_back_edge) {
  t = Deref(s, t);
  if (t.tag != kStr) return;
  std::unordered_map<uint64_t, bool> on_path;  // compound -> still being walked
  struct Frame {
    uint64_t addr;
    uint32_t next;
  };
  std::vector<Frame> stack;
  on_path.emplace(t.value, true);
  stack.push_back({t.value, 0});
  uint64_t steps = 0;
  while (!stack.empty()) {
    Frame& f = stack.back();
    if (f.next == s[f.addr].aux) {
      on_path[f.addr] = false;
      stack.pop_back();
      continue;
    }
    Cell a = Deref(s, s[f.addr + 1 + f.next++]);
    if (a.tag != kStr) continue;
    if ((++steps & (kPollCells - 1)) == 0) Poll();
    auto [it, fresh] = on_path.try_emplace(a.value, true);
    if (!fresh) {
      if (it->second && !on_back_edge(a.value)) return;
      continue;
    }
    stack.push_back({a.value, 0});
  }
}

}  // namespace

bool IsAcyclic(const Store& s, Cell t) {
  bool acyclic = true;
  WalkCompounds(s, t, [&](uint64_t) {
    acyclic = false;
    return false;  // one cycle is enough
  });
  return acyclic;
}

Cell FactorCycles(const Store& s,
                  Cell t,
                  Store& dst,
                  std::vector<std::pair<Cell, Cell>>* bindings) {
  std::vector<uint64_t> heads;                      // compounds that contain themselves, in order
  std::unordered_map<uint64_t, uint64_t> head_var;  // head -> its variable in dst
  WalkCompounds(s, t, [&](uint64_t addr) {
    if (head_var.emplace(addr, 0).second) heads.push_back(addr);
    return true;
  });
  for (uint64_t h : heads) {
    head_var[h] = dst.size();
    dst.push_back(MakeRef(dst.size()));
  }
  std::unordered_map<uint64_t, uint64_t> vars;  // src variable -> dst variable
  std::unordered_map<uint64_t, Cell> copied;    // src compound (not a head) -> dst
  std::vector<CopyItem> stack;
  // The copy of c; a head is its variable unless `expand` (its value).
  auto copy_one = [&](Cell c, bool expand) -> Cell {
    c = Deref(s, c);
    switch (c.tag) {
      case kRef: {
        auto [it, fresh] = vars.try_emplace(c.value, dst.size());
        if (fresh) dst.push_back(MakeRef(dst.size()));
        return MakeRef(it->second);
      }
      case kStr: {
        if (!expand) {
          auto h = head_var.find(c.value);
          if (h != head_var.end()) return MakeRef(h->second);
          auto done = copied.find(c.value);
          if (done != copied.end()) return done->second;
        }
        const Cell f = s[c.value];
        const uint64_t base = dst.Grow(1 + f.aux);
        dst[base] = f;
        for (uint32_t i = 0; i < f.aux; ++i) {
          dst[base + 1 + i] = Cell{};
          stack.push_back({s[c.value + 1 + i], base + 1 + i});
        }
        if (!expand) copied.emplace(c.value, MakeStrCell(base));
        return MakeStrCell(base);
      }
      case kString: {
        const size_t n = StringBlockSize(s[c.value].aux);
        const uint64_t base = dst.Grow(n);
        for (size_t i = 0; i < n; ++i) dst[base + i] = s[c.value + i];
        return Cell{base, 0, kString};
      }
      default:
        return c;
    }
  };
  auto copy = [&](Cell c, bool expand) {
    Cell root = copy_one(c, expand);
    while (!stack.empty()) {
      CopyItem it = stack.back();
      stack.pop_back();
      Cell v = copy_one(it.c, false);
      dst[it.slot] = v;
    }
    return root;
  };
  Cell tmpl = copy(t, false);
  for (uint64_t h : heads) {
    bindings->emplace_back(MakeRef(head_var[h]), copy(MakeStrCell(h), true));
  }
  return tmpl;
}

LimitPoll& ThreadLimitPoll() { return tls_poll; }

void CellVec::ResizePolled(size_t cap) {
  Cell* fresh = static_cast<Cell*>(::operator new(cap * sizeof(Cell)));
  struct Drop {
    Cell* cells;
    ~Drop() { ::operator delete(cells); }
  } drop{fresh};
  constexpr size_t kPiece = size_t{1} << 20;  // 16 MiB
  for (size_t at = 0; at < size_; at += kPiece) {
    if (at != 0 && tls_poll.fn != nullptr) {
      // The poll may throw (the old cells stay as they were) and builds its
      // error without growing a store; off during the call all the same, so
      // that a store grown by it cannot poll again.
      struct Restore {
        LimitPoll& poll;
        void (*fn)(void*);
        ~Restore() { poll.fn = fn; }
      } restore{tls_poll, tls_poll.fn};
      tls_poll.fn = nullptr;
      restore.fn(tls_poll.ctx);
    }
    std::memcpy(static_cast<void*>(fresh + at), data_ + at,
                std::min(kPiece, size_ - at) * sizeof(Cell));
  }
  drop.cells = data_;
  data_ = fresh;
  cap_ = cap;
}

}  // namespace somkb::engine::internal
