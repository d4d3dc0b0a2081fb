// SPDX-License-Identifier: BSD-3-Clause
//
// The process-wide atom table and the atoms the engine uses itself.
//
// Thread safety: Intern() takes a lock; Name() is lock-free (names live in
// chunks that never move, published before their id is handed out).
#pragma once

#include <cstdint>
#include <string_view>

#include "somkb/engine/term.h"

namespace somkb::engine::internal {

AtomId Intern(std::string_view name);
std::string_view Name(AtomId id);
// Bytes of the atoms this thread has added to the table so far (atoms are
// never freed: the queries that make them are charged for them).
uint64_t ThreadAtomBytes();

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
