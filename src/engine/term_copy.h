// SPDX-License-Identifier: BSD-3-Clause
//
// Copying terms between cell stores (findall, assert, OwnedTerm, balls,
// tables) without C++ recursion.
#pragma once

#include <cstdint>
#include <unordered_map>
#include <vector>

#include "engine/cells.h"

namespace somkb::engine::internal {

// Copies term `t` of `src` to the end of `dst`; returns the root cell
// (atomic roots take no cells). Unbound variables map to fresh variables of
// `dst`; `var_map` (src index -> dst index) may be shared between calls to
// keep sharing across several copied terms.
Cell CopyTermInto(const Store& src,
                  Cell t,
                  Store& dst,
                  std::unordered_map<uint64_t, uint64_t>* var_map = nullptr);

// Collects the unbound variables of t (depth-first, left to right, once each)
// as indices of their cells.
void TermVariables(const Store& s, Cell t, std::vector<uint64_t>& out);

}  // namespace somkb::engine::internal
