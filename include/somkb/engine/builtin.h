// SPDX-License-Identifier: BSD-3-Clause
//
// Foreign (C++) predicates. A deterministic predicate is a DetFn returning
// true (succeed once) or false (fail). A nondeterministic one is a NondetFn
// returning Outcome::kRetry to succeed and be called again on backtracking
// (with the same arguments and its redo_state() kept), kTrue to succeed for
// the last time, kFail, or kNext when this attempt's unification failed and
// the next candidate should be tried at once (bindings are undone first). Arguments are read
// through CallContext as typed TermRefs; results are given back by unifying arguments with built
// terms.
//
// Errors: the Throw* members raise a Prolog exception (an ISO error term,
// catchable with catch/3) by throwing a C++ exception that the solver
// catches; never swallow it with catch (...) inside a foreign predicate.
//
// Thread safety: a foreign function may run in several queries at once (one
// CallContext each); make shared state it touches thread-safe.
#pragma once

#include <any>
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "somkb/engine/term.h"

namespace somkb::engine {

namespace internal {
class Machine;
}

// What a nondeterministic foreign predicate reports on each call.
enum class Outcome {
  kFail,   // no (more) solutions
  kTrue,   // a solution, and the last one
  kRetry,  // a solution; call me again on backtracking
  kNext,   // no solution from this attempt: undo its bindings and call me again now
};

// The view a foreign predicate gets of its call and its query.
class CallContext {
 public:
  explicit CallContext(internal::Machine* machine, uint32_t arity) : m_(machine), arity_(arity) {}

  uint32_t arity() const { return arity_; }
  // Argument i (0-based), dereferenced.
  TermRef Arg(uint32_t i) const;

  // True on the first call of a nondeterministic predicate, false on redo.
  bool first_call() const { return first_call_; }
  // Storage that survives between the calls of one nondeterministic call;
  // destroyed when the predicate returns kTrue/kFail or its choice is cut.
  // Keep no TermRef in it (cells move); keep positions, cursors, copies.
  std::any& redo_state() { return *redo_state_; }

  // The per-query context given in QueryOptions::user_context.
  const std::any& user_context() const;

  // Unifies a and b, recording bindings so that backtracking undoes them.
  bool Unify(TermRef a, TermRef b);
  bool UnifyArg(uint32_t i, TermRef t) { return Unify(Arg(i), t); }

  // Term construction (on the query's heap; valid as TermRef says).
  TermRef MakeVar();
  TermRef MakeAtom(std::string_view name);
  TermRef MakeAtom(AtomId atom);
  TermRef MakeNil();
  TermRef MakeInt(int64_t value);
  TermRef MakeFloat(double value);
  TermRef MakeString(std::string_view text);
  TermRef MakeCompound(std::string_view name, std::span<const TermRef> args);
  TermRef MakeCompound(AtomId name, std::span<const TermRef> args);
  // [items... | tail]; tail defaults to [].
  TermRef MakeList(std::span<const TermRef> items);
  TermRef MakeList(std::span<const TermRef> items, TermRef tail);
  // Copies an OwnedTerm into the query's heap (fresh variables).
  TermRef Import(const OwnedTerm& term);

  // Standard order of terms: <0, 0, >0 as compare/3.
  int Compare(TermRef a, TermRef b) const;
  // Writes a term as write_term/2 would (operators and flags of this engine).
  std::string ToText(TermRef t, const WriteOptions& options) const;
  // Parses one term from text (no final '.' needed). On a syntax error it
  // throws syntax_error(Message). `var_names`, if given, receives Name=Var pairs.
  TermRef Parse(std::string_view text,
                std::vector<std::pair<std::string, TermRef>>* var_names = nullptr);

  // Appends text to the query's current output (stdout, the sink given in
  // QueryOptions::output, or a capture opened by with_output_to/format/3).
  void Write(std::string_view text);
  // Starts capturing output into a string; EndCapture returns what was written.
  void BeginCapture();
  std::string EndCapture();

  // Value of a Prolog flag (current_prolog_flag/2), e.g. "double_quotes".
  TermRef Flag(std::string_view name);

  // ISO errors: throw error(Formal, Context) where Context names this predicate.
  [[noreturn]] void ThrowInstantiationError();
  [[noreturn]] void ThrowTypeError(std::string_view type, TermRef culprit);
  [[noreturn]] void ThrowDomainError(std::string_view domain, TermRef culprit);
  [[noreturn]] void ThrowExistenceError(std::string_view kind, TermRef culprit);
  [[noreturn]] void ThrowPermissionError(std::string_view action,
                                         std::string_view type,
                                         TermRef culprit);
  [[noreturn]] void ThrowRepresentationError(std::string_view what);
  [[noreturn]] void ThrowEvaluationError(std::string_view what);
  [[noreturn]] void ThrowResourceError(std::string_view what);
  [[noreturn]] void ThrowSyntaxError(std::string_view message);
  // Throws error(Formal, Context) for a Formal you built.
  [[noreturn]] void ThrowError(TermRef formal);
  // Throws any ball, as throw/1.
  [[noreturn]] void Throw(TermRef ball);

  // Engine internals.
  internal::Machine* machine() const { return m_; }
  void set_redo(bool first, std::any* state) {
    first_call_ = first;
    redo_state_ = state;
  }

 private:
  internal::Machine* m_;
  uint32_t arity_;
  bool first_call_ = true;
  std::any* redo_state_ = nullptr;
};

using DetFn = std::function<bool(CallContext&)>;
using NondetFn = std::function<Outcome(CallContext&)>;

// Collects foreign predicates before they are installed into an Engine.
// Registering a name/arity twice replaces the earlier function.
class BuiltinRegistry {
 public:
  struct Entry {
    std::string name;
    uint32_t arity = 0;
    DetFn det;        // set for deterministic predicates
    NondetFn nondet;  // set for nondeterministic predicates
  };
  void AddDet(std::string_view name, uint32_t arity, DetFn fn);
  void AddNondet(std::string_view name, uint32_t arity, NondetFn fn);
  const std::vector<Entry>& entries() const { return entries_; }

 private:
  std::vector<Entry> entries_;
};

// Implemented by src/engine/library/library.cc: the library's C++ builtins.
void RegisterLibraryBuiltins(BuiltinRegistry& registry);

}  // namespace somkb::engine
