// SPDX-License-Identifier: BSD-3-Clause
//
// The process-wide atom table and the atoms the engine uses itself.
//
// Thread safety: Intern() takes a lock; Name() is lock-free (names live in
// chunks that never move, published before their id is handed out).
//
// Atom collection: an atom first interned while a query runs (its thread's
// AtomScope set) belongs to the queries that interned it and is freed when
// the last of them ends, unless it was pinned first because it reached
// something that outlives queries (a clause, a predicate, an operator, a
// flag, a global, an OwnedTerm). Atoms interned outside a query (consult,
// the embedding API) are pinned at once. A query can only reach an atom by
// interning its name or through such a pinned store, so a freed id is held
// by nobody and is reused.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string_view>
#include <unordered_set>

#include "somkb/engine/term.h"

namespace somkb::engine::internal {

AtomId Intern(std::string_view name);
std::string_view Name(AtomId id);
// Bytes of the atoms this thread has added to the table so far (atoms are
// never freed: the queries that make them are charged for them).
uint64_t ThreadAtomBytes();

// The atoms one query has interned: it holds one reference to each.
struct AtomScope {
  std::unordered_set<AtomId> owned;
};
// The scope Intern() charges atoms to on this thread (nullptr: atoms are pinned).
AtomScope*& ThreadAtomScope();
// Sets this thread's scope for its lifetime (nullptr: pin), then restores it.
class AtomScopeGuard {
 public:
  explicit AtomScopeGuard(AtomScope* scope) : saved_(ThreadAtomScope()) {
    ThreadAtomScope() = scope;
  }
  ~AtomScopeGuard() { ThreadAtomScope() = saved_; }
  AtomScopeGuard(const AtomScopeGuard&) = delete;
  AtomScopeGuard& operator=(const AtomScopeGuard&) = delete;

 private:
  AtomScope* saved_;
};
// Drops the scope's references: atoms no other query holds and none pinned are freed.
void ReleaseAtoms(AtomScope* scope);
// Keeps `id` for the life of the process (it is being stored beyond the query).
void PinAtom(AtomId id);
// Pins every atom and compound name among `n` cells.
void PinCells(const Cell* cells, size_t n);
// Atoms in the table now, and how many of them are pinned (statistics, tests).
size_t LiveAtomCount();
size_t PinnedAtomCount();

// Atoms known at compile time; Atoms() interns them on first use.
struct WellKnownAtoms {
  AtomId nil, dot, comma, semicolon, arrow, soft_arrow, neg, cut, true_, fail, false_, call, curly,
      minus, plus, error, empty, eof, user, end_of_file, var_, colon, bar, equals, caret, star,
      slash, type_error, instantiation_error, domain_error, existence_error, permission_error,
      representation_error, evaluation_error, resource_error, syntax_error, context, procedure,
      catch_, findall, on, off, codes, chars, atom, string, integer, float_, number, callable, list,
      compound, atomic, character, evaluable, zero_divisor, undefined, int_overflow, float_overflow,
      not_less_than_zero, dollar_var, system_error, static_procedure, modify, access,
      private_procedure, max_arity, character_code, text, quoted, ignore_ops, max_depth,
      variable_names, variables, singletons, number_vars, brace_terms, portray, forall,
      not_provable, inferences, time, memory, cancelled, stack, dynamic, discontiguous, multifile,
      initialization, table, op, xfx, xfy, yfx, fy, fx, xf, yf, least_sig, bool_;
};
const WellKnownAtoms& Atoms();

}  // namespace somkb::engine::internal
