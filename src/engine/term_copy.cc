// SPDX-License-Identifier: BSD-3-Clause
#include "engine/term_copy.h"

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
  auto copy_one = [&](Cell c) -> Cell {
    c = Deref(src, c);
    switch (c.tag) {
      case kRef:
        return copy_var(c.value);
      case kStr: {
        const Cell f = src[c.value];
        const uint64_t base = dst.Grow(1 + f.aux);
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
  Cell root = copy_one(t);
  while (!stack.empty()) {
    CopyItem it = stack.back();
    stack.pop_back();
    Cell c = copy_one(it.c);
    dst[it.slot] = c;
  }
  return root;
}

void TermVariables(const Store& s, Cell t, std::vector<uint64_t>& out) {
  std::unordered_set<uint64_t> seen;
  std::vector<Cell> stack{t};
  while (!stack.empty()) {
    Cell c = Deref(s, stack.back());
    stack.pop_back();
    if (c.tag == kRef) {
      if (seen.insert(c.value).second) out.push_back(c.value);
    } else if (c.tag == kStr) {
      uint32_t n = s[c.value].aux;
      for (uint32_t i = n; i-- > 0;) stack.push_back(s[c.value + 1 + i]);
    }
  }
}

}  // namespace somkb::engine::internal
