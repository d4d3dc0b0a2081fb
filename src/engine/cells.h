// SPDX-License-Identifier: BSD-3-Clause
//
// Helpers over Cell arrays shared by the reader, writer, solver and builtins.
// A Store is a CellVec (term.h); terms refer to cells by index.
#pragma once

#include <bit>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

#include "engine/atom_table.h"
#include "somkb/engine/term.h"

namespace somkb::engine::internal {

using Store = CellVec;

inline Cell MakeRef(uint64_t index) { return Cell{index, 0, kRef}; }
inline Cell MakeAtomCell(AtomId a) { return Cell{a, 0, kAtom}; }
inline Cell MakeIntCell(int64_t v) { return Cell{static_cast<uint64_t>(v), 0, kInt}; }
inline Cell MakeFloatCell(double v) { return Cell{std::bit_cast<uint64_t>(v), 0, kFloat}; }
inline Cell MakeStrCell(uint64_t functor_index) { return Cell{functor_index, 0, kStr}; }
inline Cell MakeFunctorCell(AtomId name, uint32_t arity) { return Cell{name, arity, kFunctor}; }
inline Cell MakeRawCell(uint64_t v) { return Cell{v, 0, kRaw}; }

inline int64_t IntOf(const Cell& c) { return static_cast<int64_t>(c.value); }
inline double FloatOf(const Cell& c) { return std::bit_cast<double>(c.value); }
inline AtomId AtomOf(const Cell& c) { return static_cast<AtomId>(c.value); }

inline bool SameCell(const Cell& a, const Cell& b) {
  return a.tag == b.tag && a.value == b.value && a.aux == b.aux;
}

// Follows kRef chains. An unbound variable is returned as a kRef to itself.
inline Cell Deref(const Store& s, Cell c) {
  while (c.tag == kRef) {
    const Cell& t = s[c.value];
    if (t.tag == kRef && t.value == c.value) return c;
    c = t;
  }
  return c;
}

// Appends a string block; returns the kString cell.
inline Cell PushString(Store& s, std::string_view text) {
  uint64_t header = s.size();
  s.push_back(Cell{0, static_cast<uint32_t>(text.size()), kStringHeader});
  size_t words = (text.size() + 7) / 8;
  for (size_t w = 0; w < words; ++w) {
    uint64_t v = 0;
    size_t n = text.size() - w * 8 < 8 ? text.size() - w * 8 : 8;
    std::memcpy(&v, text.data() + w * 8, n);
    s.push_back(MakeRawCell(v));
  }
  return Cell{header, 0, kString};
}

// Strings are stored 8 bytes per cell, so the text is not contiguous; copy it out.
inline std::string StringText(const Store& s, const Cell& c) {
  const Cell& h = s[c.value];
  std::string out(h.aux, '\0');
  for (size_t i = 0; i < h.aux; i += 8) {
    uint64_t v = s[c.value + 1 + i / 8].value;
    std::memcpy(out.data() + i, &v, h.aux - i < 8 ? h.aux - i : 8);
  }
  return out;
}

inline size_t StringBlockSize(uint32_t len) { return 1 + (len + 7) / 8; }

}  // namespace somkb::engine::internal
