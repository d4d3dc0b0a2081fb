// SPDX-License-Identifier: BSD-3-Clause
//
// Copying terms between cell stores (findall, assert, OwnedTerm, balls,
// tables) without C++ recursion.
#pragma once

#include <cstddef>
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
// as indices of their cells. Terminates on cyclic terms.
void TermVariables(const Store& s, Cell t, std::vector<uint64_t>& out);

// True if t is a finite tree (no compound term contains itself). Explicit
// stack; linear in the number of distinct compound terms reached.
bool IsAcyclic(const Store& s, Cell t);

// Rewrites cyclic term t as a finite template in `dst`: each compound term
// that contains itself becomes a fresh variable S_i, and (S_i, Value_i) is
// appended to *bindings, Value_i being that term with the same replacement
// (SWI-Prolog's @(Template, [S_1=Value_1, ...]) factorisation). Returns the
// template's root. Unbound variables of t map to fresh variables of `dst`.
Cell FactorCycles(const Store& s, Cell t, Store& dst, std::vector<std::pair<Cell, Cell>>* bindings);

// Long term walks (copies) poll the running query's limits through this
// hook every few thousand cells; `fn` may throw to stop the walk. Machine::Run
// installs it for its thread; nullptr fn: no polling.
struct LimitPoll {
  void (*fn)(void* ctx) = nullptr;
  void* ctx = nullptr;
  // Raises resource_error(memory) if `bytes` more, held outside the heap (a
  // text being built, a sort's index), would pass the query's budget.
  void (*charge)(void* ctx, size_t bytes) = nullptr;
  uint64_t work = 0;  // units since the last poll (PollWork)
};
LimitPoll& ThreadLimitPoll();

// Units of work between two polls: a comparison, a character or a written
// node costs well under a microsecond, so a poll comes every few ms at most.
inline constexpr uint64_t kWorkPerPoll = 4096;

// Counts `units` of work done inside one builtin call (a sort's comparisons,
// the characters of an atom being built, the nodes written): one call can
// run for seconds without an inference, so the deadline, the cancel flag and
// the memory budget are polled from here.
inline void PollWork(uint64_t units = 1) {
  LimitPoll& p = ThreadLimitPoll();
  p.work += units;
  if (p.work >= kWorkPerPoll) {
    p.work = 0;
    if (p.fn != nullptr) p.fn(p.ctx);
  }
}

// Before a builtin allocates `bytes` outside the heap: resource_error(memory)
// when that would pass the running query's budget (no query: no check).
inline void ChargeBytes(size_t bytes) {
  LimitPoll& p = ThreadLimitPoll();
  if (p.charge != nullptr) p.charge(p.ctx, bytes);
}

}  // namespace somkb::engine::internal
