// SPDX-License-Identifier: BSD-3-Clause
//
// Helpers shared by the core builtin families (builtins_*.cc): argument
// access, the ISO error constructors, and the per-family registration entry
// points that RegisterCoreBuiltins calls.
#pragma once

#include <string_view>
#include <vector>

#include "engine/atom_table.h"
#include "engine/cells.h"
#include "engine/machine.h"
#include "engine/program.h"
#include "somkb/engine/builtin.h"

namespace somkb::engine::internal {

using Ctx = CallContext;

inline Machine& M(Ctx& c) { return *c.machine(); }
inline Cell ArgCell(Ctx& c, uint32_t i) { return M(c).Deref(M(c).args()[i]); }
inline Cell AtomC(std::string_view s) { return MakeAtomCell(Intern(s)); }

[[noreturn]] inline void InstErr(Ctx& c) {
  M(c).ThrowError(MakeAtomCell(Atoms().instantiation_error), M(c).NewVar());
}
[[noreturn]] inline void TypeErr(Ctx& c, std::string_view type, Cell culprit) {
  M(c).ThrowError(M(c).NewCompound(Atoms().type_error, {AtomC(type), culprit}), M(c).NewVar());
}
[[noreturn]] inline void DomainErr(Ctx& c, std::string_view dom, Cell culprit) {
  M(c).ThrowError(M(c).NewCompound(Atoms().domain_error, {AtomC(dom), culprit}), M(c).NewVar());
}
[[noreturn]] inline void PermErr(Ctx& c,
                                 std::string_view action,
                                 std::string_view type,
                                 Cell culprit) {
  M(c).ThrowError(M(c).NewCompound(Atoms().permission_error, {AtomC(action), AtomC(type), culprit}),
                  M(c).NewVar());
}
[[noreturn]] inline void ExistErr(Ctx& c, std::string_view kind, Cell culprit) {
  M(c).ThrowError(M(c).NewCompound(Atoms().existence_error, {AtomC(kind), culprit}), M(c).NewVar());
}
[[noreturn]] inline void ReprErr(Ctx& c, std::string_view what) {
  M(c).ThrowError(M(c).NewCompound(Atoms().representation_error, {AtomC(what)}), M(c).NewVar());
}

inline int64_t NeedInt(Ctx& c, uint32_t i) {
  Cell a = ArgCell(c, i);
  if (a.tag == kRef) InstErr(c);
  if (a.tag != kInt) TypeErr(c, "integer", a);
  return IntOf(a);
}
inline AtomId NeedAtom(Ctx& c, Cell a) {
  if (a.tag == kRef) InstErr(c);
  if (a.tag != kAtom) TypeErr(c, "atom", a);
  return AtomOf(a);
}
inline bool UnifyArg(Ctx& c, uint32_t i, Cell v) { return M(c).Unify(M(c).args()[i], v); }

inline bool IsCallableCell(Cell a) { return a.tag == kAtom || a.tag == kStr; }

inline Cell PI(Machine& m, Predicate* p) {
  return m.NewCompound(Atoms().slash, {MakeAtomCell(p->name), MakeIntCell(p->arity)});
}

// Walks a list; returns false if partial (sets *tail) or not a list.
inline bool ListToVector(const Machine& m, Cell l, std::vector<Cell>& out, Cell* tail) {
  const Store& h = m.heap();
  l = Deref(h, l);
  // A list of the heap has fewer elements than the heap has cells; more
  // means a cyclic list, which is not a list (its "tail" is a list cell).
  const size_t start = out.size();
  while (l.tag == kStr && AtomOf(h[l.value]) == Atoms().dot && h[l.value].aux == 2) {
    if (out.size() - start > h.size()) break;
    out.push_back(h[l.value + 1]);
    l = Deref(h, h[l.value + 2]);
  }
  if (tail) *tail = l;
  return l.tag == kAtom && AtomOf(l) == Atoms().nil;
}

// In an isolated query (QueryOptions::isolated): permission_error(modify,
// program, Name/Arity) for a builtin that would change the shared program.
inline void RefuseInIsolatedQuery(Ctx& c, const char* name, uint32_t arity) {
  Machine& m = M(c);
  if (!m.options().isolated) return;
  PermErr(c, "modify", "program",
          m.NewCompound(Atoms().slash, {AtomC(name), MakeIntCell(static_cast<int64_t>(arity))}));
}

// Adds a deterministic or nondeterministic builtin to a registry (the
// families' tables read as rows of name, arity, function). The change_*
// rows are builtins that change the program: refused in isolated queries.
struct FamilyTable {
  BuiltinRegistry& r;
  void det(const char* name, uint32_t arity, DetFn fn) { r.AddDet(name, arity, std::move(fn)); }
  void nondet(const char* name, uint32_t arity, NondetFn fn) {
    r.AddNondet(name, arity, std::move(fn));
  }
  void change_det(const char* name, uint32_t arity, DetFn fn) {
    r.AddDet(name, arity, [name, arity, fn = std::move(fn)](Ctx& c) {
      RefuseInIsolatedQuery(c, name, arity);
      return fn(c);
    });
  }
  void change_nondet(const char* name, uint32_t arity, NondetFn fn) {
    r.AddNondet(name, arity, [name, arity, fn = std::move(fn)](Ctx& c) {
      if (c.first_call()) RefuseInIsolatedQuery(c, name, arity);
      return fn(c);
    });
  }
};

// Control constructs (solver-level, Predicate::control) and throw/halt.
void RegisterControlBuiltins(Program& program, BuiltinRegistry& r);
// Type checks, comparison, arithmetic, term construction, between/length.
void RegisterTermBuiltins(BuiltinRegistry& r);
// assert/retract/abolish/clause, declarations, predicate inspection.
void RegisterDbBuiltins(BuiltinRegistry& r);
// Prolog flags, operators, global variables, statistics.
void RegisterFlagBuiltins(BuiltinRegistry& r);
// write/print/nl & co, output capture, read_term/read.
void RegisterIoBuiltins(BuiltinRegistry& r);

}  // namespace somkb::engine::internal
