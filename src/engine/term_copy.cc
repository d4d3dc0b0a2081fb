// SPDX-License-Identifier: BSD-3-Clause
#include "engine/term_copy.h"

#include <unordered_set>

namespace somkb::engine::internal {

Cell CopyTermInto(const Store& src, Cell t, Store& dst,
                  std::unordered_map<uint64_t, uint64_t>* var_map) {
  std::unordered_map<uint64_t, uint64_t> local;
  std::unordered_map<uint64_t, uint64_t>& vars = var_map ? *var_map : local;
  struct Item {
    Cell c;
    uint64_t slot;
  };
  std::vector<Item> stack;
  auto copy_one = [&](Cell c) -> Cell {
    c = Deref(src, c);
    switch (c.tag) {
      case kRef: {
        auto it = vars.find(c.value);
        if (it != vars.end()) return MakeRef(it->second);
        uint64_t idx = dst.size();
        dst.push_back(MakeRef(idx));
        vars.emplace(c.value, idx);
        return MakeRef(idx);
      }
      case kStr: {
        const Cell f = src[c.value];
        uint64_t base = dst.size();
        dst.push_back(f);
        dst.resize(base + 1 + f.aux);
        for (uint32_t i = f.aux; i-- > 0;) stack.push_back({src[c.value + 1 + i], base + 1 + i});
        return MakeStrCell(base);
      }
      case kString: {
        const Cell h = src[c.value];
        uint64_t base = dst.size();
        size_t n = StringBlockSize(h.aux);
        for (size_t i = 0; i < n; ++i) dst.push_back(src[c.value + i]);
        return Cell{base, 0, kString};
      }
      default:
        return c;
    }
  };
  Cell root = copy_one(t);
  while (!stack.empty()) {
    Item it = stack.back();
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
