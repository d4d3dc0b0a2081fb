// SPDX-License-Identifier: BSD-3-Clause
//
// The core builtins: control, type checks, arithmetic, term construction,
// comparison, the database, flags, operators, global variables, output,
// reading and statistics. Atoms/strings, format, sorting and the list
// library are in library/.
#include "engine/builtins.h"

#include <cmath>
#include <ctime>
#include <iostream>
#include <string>

#include "engine/arith.h"
#include "engine/atom_table.h"
#include "engine/machine.h"
#include "engine/program.h"
#include "engine/reader.h"
#include "engine/term_copy.h"
#include "engine/writer.h"

namespace somkb::engine::internal {
namespace {

using Ctx = CallContext;

Machine& M(Ctx& c) { return *c.machine(); }
Cell ArgCell(Ctx& c, uint32_t i) { return M(c).Deref(M(c).args()[i]); }
Cell AtomC(std::string_view s) { return MakeAtomCell(Intern(s)); }

[[noreturn]] void InstErr(Ctx& c) {
  M(c).ThrowError(MakeAtomCell(Atoms().instantiation_error), M(c).NewVar());
}
[[noreturn]] void TypeErr(Ctx& c, std::string_view type, Cell culprit) {
  M(c).ThrowError(M(c).NewCompound(Atoms().type_error, {AtomC(type), culprit}), M(c).NewVar());
}
[[noreturn]] void DomainErr(Ctx& c, std::string_view dom, Cell culprit) {
  M(c).ThrowError(M(c).NewCompound(Atoms().domain_error, {AtomC(dom), culprit}), M(c).NewVar());
}
[[noreturn]] void PermErr(Ctx& c, std::string_view action, std::string_view type, Cell culprit) {
  M(c).ThrowError(M(c).NewCompound(Atoms().permission_error, {AtomC(action), AtomC(type), culprit}),
                  M(c).NewVar());
}
[[noreturn]] void ExistErr(Ctx& c, std::string_view kind, Cell culprit) {
  M(c).ThrowError(M(c).NewCompound(Atoms().existence_error, {AtomC(kind), culprit}), M(c).NewVar());
}
[[noreturn]] void ReprErr(Ctx& c, std::string_view what) {
  M(c).ThrowError(M(c).NewCompound(Atoms().representation_error, {AtomC(what)}), M(c).NewVar());
}

int64_t NeedInt(Ctx& c, uint32_t i) {
  Cell a = ArgCell(c, i);
  if (a.tag == kRef) InstErr(c);
  if (a.tag != kInt) TypeErr(c, "integer", a);
  return IntOf(a);
}
AtomId NeedAtom(Ctx& c, Cell a) {
  if (a.tag == kRef) InstErr(c);
  if (a.tag != kAtom) TypeErr(c, "atom", a);
  return AtomOf(a);
}
bool UnifyArg(Ctx& c, uint32_t i, Cell v) { return M(c).Unify(M(c).args()[i], v); }

bool IsCallableCell(Cell a) { return a.tag == kAtom || a.tag == kStr; }

Cell PI(Machine& m, Predicate* p) {
  return m.NewCompound(Atoms().slash, {MakeAtomCell(p->name), MakeIntCell(p->arity)});
}

// Walks a list; returns false if partial (sets *tail) or not a list.
bool ListToVector(const Machine& m, Cell l, std::vector<Cell>& out, Cell* tail) {
  const Store& h = m.heap();
  l = Deref(h, l);
  while (l.tag == kStr && AtomOf(h[l.value]) == Atoms().dot && h[l.value].aux == 2) {
    out.push_back(h[l.value + 1]);
    l = Deref(h, h[l.value + 2]);
  }
  if (tail) *tail = l;
  return l.tag == kAtom && AtomOf(l) == Atoms().nil;
}

// --- control --------------------------------------------------------------------

void SetControl(Program& p, const char* name, uint32_t arity, int id) {
  p.Lookup(Intern(name), arity)->control.store(id);
  p.Lookup(Intern(name), arity)->defined.store(true);
}

// --- arithmetic -----------------------------------------------------------------

bool ArithCompare(Ctx& c, int op) {
  Num a = Eval(M(c), M(c).args()[0]);
  Num b = Eval(M(c), M(c).args()[1]);
  int r = CompareNum(a, b);
  switch (op) {
    case 0:
      return r == 0;
    case 1:
      return r != 0;
    case 2:
      return r < 0;
    case 3:
      return r > 0;
    case 4:
      return r <= 0;
    default:
      return r >= 0;
  }
}

// --- term construction ------------------------------------------------------------

bool Functor(Ctx& c) {
  Machine& m = M(c);
  Cell t = ArgCell(c, 0);
  if (t.tag != kRef) {
    if (t.tag == kStr) {
      const Cell f = m.heap()[t.value];
      return UnifyArg(c, 1, MakeAtomCell(AtomOf(f))) && UnifyArg(c, 2, MakeIntCell(f.aux));
    }
    return UnifyArg(c, 1, t) && UnifyArg(c, 2, MakeIntCell(0));
  }
  Cell name = ArgCell(c, 1);
  Cell arity = ArgCell(c, 2);
  if (name.tag == kRef || arity.tag == kRef) InstErr(c);
  if (arity.tag != kInt) TypeErr(c, "integer", arity);
  int64_t n = IntOf(arity);
  if (n < 0) DomainErr(c, "not_less_than_zero", arity);
  if (n > 1000000) ReprErr(c, "max_arity");
  if (name.tag == kStr) TypeErr(c, "atomic", name);
  if (n == 0) return UnifyArg(c, 0, name);
  if (name.tag != kAtom) TypeErr(c, name.tag == kStr ? "atomic" : "atom", name);
  uint64_t base = m.heap().size();
  m.heap().push_back(MakeFunctorCell(AtomOf(name), static_cast<uint32_t>(n)));
  for (int64_t i = 0; i < n; ++i) {
    uint64_t v = m.heap().size();
    m.heap().push_back(MakeRef(v));
  }
  return UnifyArg(c, 0, MakeStrCell(base));
}

Outcome Arg(Ctx& c) {
  Machine& m = M(c);
  Cell n = ArgCell(c, 0);
  Cell t = ArgCell(c, 1);
  if (t.tag == kRef) InstErr(c);
  if (t.tag != kStr) TypeErr(c, "compound", t);
  uint32_t arity = m.heap()[t.value].aux;
  if (n.tag == kInt) {
    int64_t i = IntOf(n);
    if (i < 1 || i > arity) return Outcome::kFail;
    return UnifyArg(c, 2, m.heap()[t.value + static_cast<uint64_t>(i)]) ? Outcome::kTrue
                                                                        : Outcome::kFail;
  }
  if (n.tag != kRef) TypeErr(c, "integer", n);
  if (c.first_call()) c.redo_state() = uint32_t{1};
  uint32_t i = std::any_cast<uint32_t>(c.redo_state());
  while (i <= arity) {
    c.redo_state() = i + 1;
    // Bindings of a failed attempt are undone before the next call.
    if (UnifyArg(c, 0, MakeIntCell(i)) && UnifyArg(c, 2, m.heap()[t.value + i])) {
      return i == arity ? Outcome::kTrue : Outcome::kRetry;
    }
    if (i == arity) return Outcome::kFail;
    return Outcome::kNext;
  }
  return Outcome::kFail;
}

bool Univ(Ctx& c) {
  Machine& m = M(c);
  Cell t = ArgCell(c, 0);
  if (t.tag != kRef) {
    std::vector<Cell> items;
    if (t.tag == kStr) {
      const Cell f = m.heap()[t.value];
      items.push_back(MakeAtomCell(AtomOf(f)));
      for (uint32_t i = 0; i < f.aux; ++i) items.push_back(m.heap()[t.value + 1 + i]);
    } else {
      items.push_back(t);
    }
    return UnifyArg(c, 1, m.NewList(items, MakeAtomCell(Atoms().nil)));
  }
  std::vector<Cell> items;
  Cell tail;
  Cell l = ArgCell(c, 1);
  if (!ListToVector(m, l, items, &tail)) {
    if (tail.tag == kRef) InstErr(c);
    TypeErr(c, "list", l);
  }
  if (items.empty()) DomainErr(c, "non_empty_list", MakeAtomCell(Atoms().nil));
  Cell head = m.Deref(items[0]);
  if (head.tag == kRef) InstErr(c);
  if (items.size() == 1) {
    if (head.tag == kStr) TypeErr(c, "atomic", head);
    return UnifyArg(c, 0, head);
  }
  if (head.tag == kStr) TypeErr(c, "atomic", head);
  if (head.tag != kAtom) TypeErr(c, "atom", head);
  std::vector<Cell> args(items.begin() + 1, items.end());
  return UnifyArg(c, 0, m.NewCompound(AtomOf(head), args));
}

bool CopyTerm(Ctx& c) {
  Machine& m = M(c);
  Cell copy = CopyTermInto(m.heap(), m.args()[0], m.heap());
  return UnifyArg(c, 1, copy);
}

bool TermVars(Ctx& c) {
  Machine& m = M(c);
  std::vector<uint64_t> vars;
  TermVariables(m.heap(), m.args()[0], vars);
  std::vector<Cell> items;
  for (uint64_t v : vars) items.push_back(MakeRef(v));
  return UnifyArg(c, 1, m.NewList(items, MakeAtomCell(Atoms().nil)));
}

bool SetArg(Ctx& c, bool backtrackable) {
  Machine& m = M(c);
  int64_t i = NeedInt(c, 0);
  Cell t = ArgCell(c, 1);
  if (t.tag == kRef) InstErr(c);
  if (t.tag != kStr) TypeErr(c, "compound", t);
  uint32_t arity = m.heap()[t.value].aux;
  if (i < 1 || i > arity) return false;
  Cell v = m.args()[2];
  if (backtrackable) {
    m.TrailedAssign(t.value + static_cast<uint64_t>(i), v);
  } else {
    Cell copy = CopyTermInto(m.heap(), v, m.heap());
    m.heap()[t.value + static_cast<uint64_t>(i)] = copy;
  }
  return true;
}

bool NumberVars(Ctx& c) {
  Machine& m = M(c);
  int64_t n = NeedInt(c, 1);
  std::vector<uint64_t> vars;
  TermVariables(m.heap(), m.args()[0], vars);
  for (uint64_t v : vars) {
    Cell t = m.NewCompound(Atoms().dollar_var, {MakeIntCell(n++)});
    m.Bind(v, t);
  }
  return UnifyArg(c, 2, MakeIntCell(n));
}

// --- globals --------------------------------------------------------------------

bool NbSetval(Ctx& c) {
  Machine& m = M(c);
  AtomId key = NeedAtom(c, ArgCell(c, 0));
  OwnedTerm value = OwnedTerm::Copy(TermRef(&m.heap(), m.args()[1]));
  m.bglobals().erase(key);
  std::lock_guard<std::mutex> lock(m.program()->globals_mu);
  m.program()->globals.insert_or_assign(key, std::move(value));
  return true;
}

bool BSetval(Ctx& c) {
  Machine& m = M(c);
  AtomId key = NeedAtom(c, ArgCell(c, 0));
  auto it = m.bglobals().find(key);
  if (it == m.bglobals().end()) {
    uint64_t idx = m.heap().size();
    m.heap().push_back(m.args()[1]);
    m.bglobals()[key] = idx;
  } else {
    m.TrailedAssign(it->second, m.args()[1]);
  }
  return true;
}

bool GetVal(Ctx& c) {
  Machine& m = M(c);
  Cell k = ArgCell(c, 0);
  AtomId key = NeedAtom(c, k);
  auto it = m.bglobals().find(key);
  if (it != m.bglobals().end()) return UnifyArg(c, 1, m.heap()[it->second]);
  OwnedTerm value;
  {
    std::lock_guard<std::mutex> lock(m.program()->globals_mu);
    auto g = m.program()->globals.find(key);
    if (g == m.program()->globals.end()) ExistErr(c, "variable", k);
    value = g->second;
  }
  return UnifyArg(c, 1, CopyTermInto(value.cells(), value.root(), m.heap()));
}

// --- between/length ------------------------------------------------------------------

Outcome Between(Ctx& c) {
  Machine& m = M(c);
  if (c.first_call()) {
    int64_t lo = NeedInt(c, 0);
    Cell hi_c = ArgCell(c, 1);
    int64_t hi;
    if (hi_c.tag == kRef) InstErr(c);
    if (hi_c.tag == kAtom && (Name(AtomOf(hi_c)) == "inf" || Name(AtomOf(hi_c)) == "infinite")) {
      hi = INT64_MAX;
    } else if (hi_c.tag != kInt) {
      TypeErr(c, "integer", hi_c);
    } else {
      hi = IntOf(hi_c);
    }
    Cell x = ArgCell(c, 2);
    if (x.tag == kInt) return (IntOf(x) >= lo && IntOf(x) <= hi) ? Outcome::kTrue : Outcome::kFail;
    if (x.tag != kRef) TypeErr(c, "integer", x);
    if (lo > hi) return Outcome::kFail;
    c.redo_state() = std::pair<int64_t, int64_t>(lo, hi);
  }
  auto [i, hi] = std::any_cast<std::pair<int64_t, int64_t>>(c.redo_state());
  if (i > hi) return Outcome::kFail;
  c.redo_state() = std::pair<int64_t, int64_t>(i == INT64_MAX ? i : i + 1, i == hi ? hi - 1 : hi);
  if (!m.Unify(m.args()[2], MakeIntCell(i))) return Outcome::kFail;
  return i == hi ? Outcome::kTrue : Outcome::kRetry;
}

Outcome Length(Ctx& c) {
  Machine& m = M(c);
  if (c.first_call()) {
    std::vector<Cell> items;
    Cell tail;
    bool proper = ListToVector(m, m.args()[0], items, &tail);
    Cell n = ArgCell(c, 1);
    if (n.tag != kRef && n.tag != kInt) TypeErr(c, "integer", n);
    if (n.tag == kInt && IntOf(n) < 0) DomainErr(c, "not_less_than_zero", n);
    if (proper)
      return m.Unify(n, MakeIntCell(static_cast<int64_t>(items.size()))) ? Outcome::kTrue
                                                                         : Outcome::kFail;
    if (tail.tag != kRef) return Outcome::kFail;
    if (n.tag == kInt) {
      int64_t extra = IntOf(n) - static_cast<int64_t>(items.size());
      if (extra < 0) return Outcome::kFail;
      if (static_cast<size_t>(extra) * 3 * sizeof(Cell) > m.options().limits.max_memory_bytes) {
        m.ThrowResource(Atoms().memory);
      }
      std::vector<Cell> fresh;
      for (int64_t i = 0; i < extra; ++i) fresh.push_back(m.NewVar());
      return m.Unify(tail, m.NewList(fresh, MakeAtomCell(Atoms().nil))) ? Outcome::kTrue
                                                                        : Outcome::kFail;
    }
    c.redo_state() = static_cast<int64_t>(0);
  }
  // Enumerate lengths of the partial list.
  int64_t k = std::any_cast<int64_t>(c.redo_state());
  c.redo_state() = k + 1;
  std::vector<Cell> items;
  Cell tail;
  ListToVector(m, m.args()[0], items, &tail);
  std::vector<Cell> fresh;
  for (int64_t i = 0; i < k; ++i) fresh.push_back(m.NewVar());
  if (!m.Unify(tail, m.NewList(fresh, MakeAtomCell(Atoms().nil)))) return Outcome::kFail;
  if (!m.Unify(m.args()[1], MakeIntCell(static_cast<int64_t>(items.size()) + k)))
    return Outcome::kFail;
  return Outcome::kRetry;
}

// --- database ----------------------------------------------------------------------

// Splits a clause term into head and body; checks what ISO checks.
void ClauseParts(Ctx& c, Cell t, Cell* head, Cell* body) {
  Machine& m = M(c);
  t = m.Deref(t);
  if (t.tag == kRef) InstErr(c);
  *head = t;
  *body = MakeAtomCell(Atoms().true_);
  if (t.tag == kStr && AtomOf(m.heap()[t.value]) == Intern(":-") && m.heap()[t.value].aux == 2) {
    *head = m.Deref(m.heap()[t.value + 1]);
    *body = m.Deref(m.heap()[t.value + 2]);
  }
  if (head->tag == kRef) InstErr(c);
  if (!IsCallableCell(*head)) TypeErr(c, "callable", *head);
}

Predicate* PredOf(Machine& m, Cell head, bool create) {
  AtomId name = head.tag == kAtom ? AtomOf(head) : AtomOf(m.heap()[head.value]);
  uint32_t arity = head.tag == kAtom ? 0 : m.heap()[head.value].aux;
  return create ? m.program()->Lookup(name, arity) : m.program()->Find(name, arity);
}

// Checks that every goal of a body is callable (ISO: type_error(callable, Body)).
bool BodyCallable(const Machine& m, Cell body) {
  std::vector<Cell> stack{body};
  while (!stack.empty()) {
    Cell b = Deref(m.heap(), stack.back());
    stack.pop_back();
    if (b.tag == kRef) continue;
    if (b.tag == kInt || b.tag == kFloat || b.tag == kString) return false;
    if (b.tag == kStr) {
      const Cell f = m.heap()[b.value];
      AtomId n = AtomOf(f);
      if (f.aux == 2 && (n == Atoms().comma || n == Atoms().semicolon || n == Atoms().arrow)) {
        stack.push_back(m.heap()[b.value + 1]);
        stack.push_back(m.heap()[b.value + 2]);
      }
    }
  }
  return true;
}

bool Assert(Ctx& c, bool at_end) {
  Machine& m = M(c);
  Cell head, body;
  ClauseParts(c, m.args()[0], &head, &body);
  if (!BodyCallable(m, body)) TypeErr(c, "callable", body);
  Predicate* p = PredOf(m, head, true);
  if (p->control.load() != 0 || p->foreign.load() ||
      (p->defined.load() && !p->dynamic.load() && !p->library.load())) {
    PermErr(c, "modify", "static_procedure", PI(m, p));
  }
  if (!p->defined.load()) p->dynamic.store(true);
  std::string err = m.program()->AddClause(m.heap(), m.args()[0], at_end, false);
  if (!err.empty()) PermErr(c, "modify", "static_procedure", PI(m, p));
  return true;
}

struct ClauseCursor {
  ClauseArray* arr = nullptr;
  uint32_t size = 0;
  uint64_t gen = 0;
  uint32_t pos = 0;
};

// Shared by clause/2 and retract/1: next clause whose head and body unify.
Outcome ClauseStep(Ctx& c, bool retract) {
  Machine& m = M(c);
  Cell head, body;
  if (retract) {
    ClauseParts(c, m.args()[0], &head, &body);
  } else {
    head = ArgCell(c, 0);
    body = m.args()[1];
    if (head.tag == kRef) InstErr(c);
    if (!IsCallableCell(head)) TypeErr(c, "callable", head);
    Cell b = m.Deref(body);
    if (b.tag == kInt || b.tag == kFloat) TypeErr(c, "callable", b);
  }
  Predicate* p = PredOf(m, head, false);
  if (c.first_call()) {
    if (p == nullptr) return Outcome::kFail;
    if (p->control.load() != 0 || p->foreign.load()) {
      PermErr(c, retract ? "modify" : "access", retract ? "static_procedure" : "private_procedure",
              PI(m, p));
    }
    if (retract && !p->dynamic.load() && p->defined.load())
      PermErr(c, "modify", "static_procedure", PI(m, p));
    ClauseCursor cur;
    cur.arr = p->clauses.load(std::memory_order_acquire);
    if (cur.arr == nullptr) return Outcome::kFail;
    cur.size = cur.arr->size.load(std::memory_order_acquire);
    cur.gen = m.program()->generation();
    c.redo_state() = cur;
  }
  ClauseCursor cur = std::any_cast<ClauseCursor>(c.redo_state());
  while (cur.pos < cur.size) {
    Clause* cl = cur.arr->slots[cur.pos++];
    if (!cl->visible(cur.gen)) continue;
    c.redo_state() = cur;
    Cell h, b;
    m.RenameClause(*cl, &h, &b);
    if (m.Unify(head, h) && m.Unify(body, b)) {
      if (retract) m.program()->Erase(cl);
      return Outcome::kRetry;
    }
    return Outcome::kNext;
  }
  return Outcome::kFail;
}

bool RetractAll(Ctx& c) {
  Machine& m = M(c);
  Cell head = ArgCell(c, 0);
  if (head.tag == kRef) InstErr(c);
  if (!IsCallableCell(head)) TypeErr(c, "callable", head);
  Predicate* p = PredOf(m, head, true);
  if (p->control.load() != 0 || p->foreign.load())
    PermErr(c, "modify", "static_procedure", PI(m, p));
  if (!p->defined.load()) {
    p->dynamic.store(true);
    p->defined.store(true);
    return true;
  }
  if (!p->dynamic.load()) PermErr(c, "modify", "static_procedure", PI(m, p));
  ClauseArray* arr = p->clauses.load(std::memory_order_acquire);
  if (arr == nullptr) return true;
  uint32_t size = arr->size.load(std::memory_order_acquire);
  uint64_t gen = m.program()->generation();
  for (uint32_t i = 0; i < size; ++i) {
    Clause* cl = arr->slots[i];
    if (!cl->visible(gen)) continue;
    if (m.Matches(head, *cl)) m.program()->Erase(cl);
  }
  return true;
}

// Applies fn to each Name/Arity in a (possibly comma- or list-) sequence.
template <typename Fn>
void ForEachPI(Ctx& c, Cell spec, Fn fn) {
  Machine& m = M(c);
  std::vector<Cell> stack{spec};
  while (!stack.empty()) {
    Cell s = m.Deref(stack.back());
    stack.pop_back();
    if (s.tag == kRef) InstErr(c);
    if (s.tag == kAtom && AtomOf(s) == Atoms().nil) continue;
    if (s.tag == kStr) {
      const Cell f = m.heap()[s.value];
      if ((AtomOf(f) == Atoms().comma || AtomOf(f) == Atoms().dot) && f.aux == 2) {
        stack.push_back(m.heap()[s.value + 2]);
        stack.push_back(m.heap()[s.value + 1]);
        continue;
      }
      if (AtomOf(f) == Atoms().slash && f.aux == 2) {
        Cell n = m.Deref(m.heap()[s.value + 1]);
        Cell a = m.Deref(m.heap()[s.value + 2]);
        if (n.tag == kRef || a.tag == kRef) InstErr(c);
        if (n.tag != kAtom) TypeErr(c, "atom", n);
        if (a.tag != kInt) TypeErr(c, "integer", a);
        if (IntOf(a) < 0) DomainErr(c, "not_less_than_zero", a);
        fn(m.program()->Lookup(AtomOf(n), static_cast<uint32_t>(IntOf(a))));
        continue;
      }
      if (AtomOf(f) == Intern("//") && f.aux == 2) {
        Cell n = m.Deref(m.heap()[s.value + 1]);
        Cell a = m.Deref(m.heap()[s.value + 2]);
        if (n.tag != kAtom || a.tag != kInt) TypeErr(c, "predicate_indicator", s);
        fn(m.program()->Lookup(AtomOf(n), static_cast<uint32_t>(IntOf(a) + 2)));
        continue;
      }
      if (AtomOf(f) == Atoms().colon && f.aux == 2) {  // module:PI, module ignored
        stack.push_back(m.heap()[s.value + 2]);
        continue;
      }
    }
    TypeErr(c, "predicate_indicator", s);
  }
}

bool Abolish(Ctx& c) {
  Machine& m = M(c);
  Cell s = ArgCell(c, 0);
  if (s.tag == kRef) InstErr(c);
  if (s.tag != kStr || AtomOf(m.heap()[s.value]) != Atoms().slash || m.heap()[s.value].aux != 2) {
    TypeErr(c, "predicate_indicator", s);
  }
  Cell n = m.Deref(m.heap()[s.value + 1]);
  Cell a = m.Deref(m.heap()[s.value + 2]);
  if (n.tag == kRef || a.tag == kRef) InstErr(c);
  if (n.tag != kAtom) TypeErr(c, "atom", n);
  if (a.tag != kInt) TypeErr(c, "integer", a);
  if (IntOf(a) < 0) DomainErr(c, "not_less_than_zero", a);
  Predicate* p = m.program()->Find(AtomOf(n), static_cast<uint32_t>(IntOf(a)));
  if (p == nullptr) return true;
  if (p->control.load() != 0 || p->foreign.load() || (p->defined.load() && !p->dynamic.load())) {
    PermErr(c, "modify", "static_procedure", s);
  }
  std::lock_guard<std::mutex> lock(m.program()->db_mutex());
  m.program()->EraseAll(p);
  p->dynamic.store(false);
  p->defined.store(false);
  return true;
}

// --- flags -------------------------------------------------------------------------

const char* const kFlagNames[] = {"bounded",
                                  "max_integer",
                                  "min_integer",
                                  "integer_rounding_function",
                                  "double_quotes",
                                  "occurs_check",
                                  "unknown",
                                  "debug",
                                  "max_arity",
                                  "char_conversion",
                                  "last_call_optimisation",
                                  "max_tagged_integer",
                                  "min_tagged_integer",
                                  "version",
                                  "dialect"};

Cell FlagValue(Machine& m, AtomId name) {
  Program& p = *m.program();
  std::string_view n = Name(name);
  if (n == "bounded") return AtomC("true");
  if (n == "max_integer") return MakeIntCell(INT64_MAX);
  if (n == "min_integer") return MakeIntCell(INT64_MIN);
  if (n == "max_tagged_integer") return MakeIntCell((int64_t{1} << 60) - 1);
  if (n == "min_tagged_integer") return MakeIntCell(-(int64_t{1} << 60));
  if (n == "integer_rounding_function") return AtomC("toward_zero");
  if (n == "double_quotes") {
    switch (p.double_quotes.load()) {
      case DoubleQuotes::kCodes:
        return AtomC("codes");
      case DoubleQuotes::kChars:
        return AtomC("chars");
      case DoubleQuotes::kAtom:
        return AtomC("atom");
      case DoubleQuotes::kString:
        return AtomC("string");
    }
  }
  if (n == "occurs_check") return AtomC(p.occurs_check.load() ? "true" : "false");
  if (n == "unknown") {
    int u = p.unknown_error.load();
    return AtomC(u == 1 ? "error" : u == 2 ? "warning" : "fail");
  }
  if (n == "debug") return AtomC("off");
  if (n == "max_arity") return AtomC("unbounded");
  if (n == "char_conversion") return AtomC("false");
  if (n == "last_call_optimisation") return AtomC("true");
  if (n == "version") return MakeIntCell(100);
  if (n == "dialect") return AtomC("somkb");
  std::lock_guard<std::mutex> lock(p.flag_mu);
  auto it = p.user_flags.find(name);
  if (it != p.user_flags.end())
    return CopyTermInto(it->second.cells(), it->second.root(), m.heap());
  return Cell{0, 0, kUnset};
}

Outcome CurrentFlag(Ctx& c) {
  Machine& m = M(c);
  Cell f = ArgCell(c, 0);
  if (f.tag != kRef) {
    if (f.tag != kAtom) TypeErr(c, "atom", f);
    Cell v = FlagValue(m, AtomOf(f));
    if (v.tag == kUnset) DomainErr(c, "prolog_flag", f);
    return UnifyArg(c, 1, v) ? Outcome::kTrue : Outcome::kFail;
  }
  if (c.first_call()) c.redo_state() = size_t{0};
  size_t i = std::any_cast<size_t>(c.redo_state());
  constexpr size_t kN = sizeof(kFlagNames) / sizeof(kFlagNames[0]);
  if (i >= kN) return Outcome::kFail;
  c.redo_state() = i + 1;
  Cell name = AtomC(kFlagNames[i]);
  if (UnifyArg(c, 0, name) && UnifyArg(c, 1, FlagValue(m, AtomOf(name)))) {
    return i + 1 == kN ? Outcome::kTrue : Outcome::kRetry;
  }
  return i + 1 == kN ? Outcome::kFail : Outcome::kNext;
}

bool SetFlag(Ctx& c) {
  Machine& m = M(c);
  Program& p = *m.program();
  Cell f = ArgCell(c, 0);
  Cell v = ArgCell(c, 1);
  if (f.tag == kRef || v.tag == kRef) InstErr(c);
  if (f.tag != kAtom) TypeErr(c, "atom", f);
  std::string_view n = Name(AtomOf(f));
  auto bad_value = [&] { DomainErr(c, "flag_value", m.NewCompound(Atoms().plus, {f, v})); };
  if (n == "double_quotes") {
    if (v.tag != kAtom) bad_value();
    std::string_view s = Name(AtomOf(v));
    if (s == "codes")
      p.double_quotes = DoubleQuotes::kCodes;
    else if (s == "chars")
      p.double_quotes = DoubleQuotes::kChars;
    else if (s == "atom")
      p.double_quotes = DoubleQuotes::kAtom;
    else if (s == "string")
      p.double_quotes = DoubleQuotes::kString;
    else
      bad_value();
    return true;
  }
  if (n == "occurs_check") {
    if (v.tag != kAtom) bad_value();
    std::string_view s = Name(AtomOf(v));
    if (s == "true" || s == "error")
      p.occurs_check = true;
    else if (s == "false")
      p.occurs_check = false;
    else
      bad_value();
    return true;
  }
  if (n == "unknown") {
    if (v.tag != kAtom) bad_value();
    std::string_view s = Name(AtomOf(v));
    if (s == "error")
      p.unknown_error = 1;
    else if (s == "warning")
      p.unknown_error = 2;
    else if (s == "fail")
      p.unknown_error = 0;
    else
      bad_value();
    return true;
  }
  if (n == "debug" || n == "char_conversion") {
    if (v.tag != kAtom || (Name(AtomOf(v)) != "true" && Name(AtomOf(v)) != "false" &&
                           Name(AtomOf(v)) != "on" && Name(AtomOf(v)) != "off")) {
      bad_value();
    }
    return true;
  }
  for (const char* ro : kFlagNames) {
    if (n == ro) PermErr(c, "modify", "flag", f);
  }
  std::lock_guard<std::mutex> lock(p.flag_mu);
  auto it = p.user_flags.find(AtomOf(f));
  if (it == p.user_flags.end())
    DomainErr(c, "prolog_flag", f);  // create_prolog_flag/3 makes new ones
  it->second = OwnedTerm::Copy(TermRef(&m.heap(), v));
  return true;
}

// --- operators ---------------------------------------------------------------------

bool Op(Ctx& c) {
  Machine& m = M(c);
  Cell pc = ArgCell(c, 0);
  Cell tc = ArgCell(c, 1);
  Cell names = ArgCell(c, 2);
  if (pc.tag == kRef || tc.tag == kRef || names.tag == kRef) InstErr(c);
  if (pc.tag != kInt) TypeErr(c, "integer", pc);
  if (IntOf(pc) < 0 || IntOf(pc) > 1200) DomainErr(c, "operator_priority", pc);
  if (tc.tag != kAtom) TypeErr(c, "atom", tc);
  OpType type = OpTypeFromAtom(AtomOf(tc));
  if (type == OpType::kNone) DomainErr(c, "operator_specifier", tc);
  std::vector<Cell> list;
  if (names.tag == kAtom && AtomOf(names) != Atoms().nil) {
    list.push_back(names);
  } else {
    Cell tail;
    if (!ListToVector(m, names, list, &tail)) {
      if (tail.tag == kRef) InstErr(c);
      TypeErr(c, "list", names);
    }
  }
  for (Cell n : list) {
    n = m.Deref(n);
    if (n.tag == kRef) InstErr(c);
    if (n.tag != kAtom) TypeErr(c, "atom", n);
    AtomId a = AtomOf(n);
    if (a == Atoms().comma) PermErr(c, "modify", "operator", n);
    if (a == Atoms().nil || a == Atoms().curly) PermErr(c, "create", "operator", n);
    if (a == Atoms().bar && ((IntOf(pc) < 1001 && IntOf(pc) != 0) || !IsInfixType(type))) {
      PermErr(c, "create", "operator", n);
    }
    OpDef d = m.program()->ops().Lookup(a);
    if (IsInfixType(type) && d.postfix) PermErr(c, "create", "operator", n);
    if (IsPostfixType(type) && d.infix) PermErr(c, "create", "operator", n);
  }
  for (Cell n : list) m.program()->ops().Add(AtomOf(m.Deref(n)), static_cast<int>(IntOf(pc)), type);
  return true;
}

Outcome CurrentOp(Ctx& c) {
  Machine& m = M(c);
  if (c.first_call()) {
    Cell p = ArgCell(c, 0);
    Cell t = ArgCell(c, 1);
    Cell n = ArgCell(c, 2);
    if (p.tag != kRef && (p.tag != kInt || IntOf(p) < 0 || IntOf(p) > 1200))
      DomainErr(c, "operator_priority", p);
    if (t.tag != kRef && (t.tag != kAtom || OpTypeFromAtom(AtomOf(t)) == OpType::kNone)) {
      DomainErr(c, "operator_specifier", t);
    }
    if (n.tag != kRef && n.tag != kAtom) TypeErr(c, "atom", n);
    c.redo_state() = std::pair<std::vector<OpEntry>, size_t>(m.program()->ops().All(), 0);
  }
  auto& st = std::any_cast<std::pair<std::vector<OpEntry>, size_t>&>(c.redo_state());
  while (st.second < st.first.size()) {
    const OpEntry e = st.first[st.second++];
    bool last = st.second == st.first.size();
    if (UnifyArg(c, 0, MakeIntCell(e.priority)) &&
        UnifyArg(c, 1, MakeAtomCell(OpTypeAtom(e.type))) && UnifyArg(c, 2, MakeAtomCell(e.name))) {
      return last ? Outcome::kTrue : Outcome::kRetry;
    }
    return last ? Outcome::kFail : Outcome::kNext;
  }
  return Outcome::kFail;
}

// --- output ------------------------------------------------------------------------

// The stream argument of write/2 & co: user_output (the query sink) or user_error.
bool ToStderr(Ctx& c, uint32_t i) {
  Cell s = ArgCell(c, i);
  if (s.tag == kRef) InstErr(c);
  if (s.tag == kAtom) {
    std::string_view n = Name(AtomOf(s));
    if (n == "user_error") return true;
    if (n == "user_output" || n == "current_output") return false;
  }
  ExistErr(c, "stream", s);
}

void Emit(Ctx& c, bool err, std::string_view text) {
  if (err) {
    M(c).Flush();
    std::cerr << text;
    std::cerr.flush();
  } else {
    M(c).Write(text);
  }
}

WriteOptions ParseWriteOptions(Ctx& c, Cell opts) {
  Machine& m = M(c);
  WriteOptions o;
  o.quoted = false;
  o.number_vars = false;
  std::vector<Cell> list;
  Cell tail;
  if (!ListToVector(m, opts, list, &tail)) {
    if (tail.tag == kRef) InstErr(c);
    TypeErr(c, "list", opts);
  }
  for (Cell e : list) {
    e = m.Deref(e);
    if (e.tag == kRef) InstErr(c);
    if (e.tag != kStr || m.heap()[e.value].aux != 1) DomainErr(c, "write_option", e);
    std::string_view n = Name(AtomOf(m.heap()[e.value]));
    Cell v = m.Deref(m.heap()[e.value + 1]);
    if (v.tag == kRef) InstErr(c);
    auto flag = [&]() {
      if (v.tag != kAtom || (Name(AtomOf(v)) != "true" && Name(AtomOf(v)) != "false"))
        DomainErr(c, "write_option", e);
      return Name(AtomOf(v)) == "true";
    };
    if (n == "quoted")
      o.quoted = flag();
    else if (n == "ignore_ops")
      o.ignore_ops = flag();
    else if (n == "numbervars")
      o.number_vars = flag();
    else if (n == "portray" || n == "portrayed")
      flag();
    else if (n == "brace_terms")
      o.brace_terms = flag();
    else if (n == "max_depth") {
      if (v.tag != kInt) DomainErr(c, "write_option", e);
      o.max_depth = static_cast<int>(IntOf(v));
    } else if (n == "character_escapes" || n == "fullstop" || n == "nl" || n == "spacing" ||
               n == "attributes" || n == "cycles" || n == "dotlists" || n == "partial" ||
               n == "variable_names" || n == "priority") {
      // accepted, not needed here
    } else {
      DomainErr(c, "write_option", e);
    }
  }
  return o;
}

WriteOptions Quoted(bool q) {
  WriteOptions o;
  o.quoted = q;
  o.number_vars = true;
  return o;
}

// --- read_term ---------------------------------------------------------------------

bool ReadTermFromStdin(Ctx& c, Cell term_arg, Cell opts) {
  Machine& m = M(c);
  static std::mutex stdin_mu;
  std::lock_guard<std::mutex> lock(stdin_mu);
  static std::string pending;  // text read past the last term
  std::string text = pending;
  while (true) {
    // Try to read one term from what we have.
    Reader r(text, m.program()->ops(), m.read_options());
    Store scratch;
    ReadTerm rt;
    SyntaxError err;
    bool at_end = r.AtEnd();
    if (!at_end) {
      // Find the end of the first clause by reading it.
      Reader r2(text, m.program()->ops(), m.read_options());
      int res = r2.Next(m.heap(), &rt, &err);
      bool need_more = res < 0 && (err.message.find("end of file") != std::string::npos ||
                                   err.message.find("unterminated") != std::string::npos);
      if (!need_more || std::cin.eof()) {
        if (res < 0) {
          pending.clear();
          m.ThrowError(m.NewCompound(Atoms().syntax_error, {AtomC(err.message)}), m.NewVar());
        }
        if (res > 0) {
          // Keep what follows this term.
          pending = text.substr(r2.consumed());
          Cell vn = MakeAtomCell(Atoms().nil);
          std::vector<Cell> pairs, vars;
          for (const auto& [name, v] : rt.var_names) {
            pairs.push_back(m.NewCompound(Atoms().equals, {AtomC(name), v}));
            vars.push_back(v);
          }
          std::vector<Cell> list;
          Cell tail;
          ListToVector(m, opts, list, &tail);
          for (Cell o : list) {
            o = m.Deref(o);
            if (o.tag != kStr || m.heap()[o.value].aux != 1) continue;
            std::string_view n = Name(AtomOf(m.heap()[o.value]));
            if (n == "variable_names" && !m.Unify(m.heap()[o.value + 1], m.NewList(pairs, vn)))
              return false;
            if (n == "variables" && !m.Unify(m.heap()[o.value + 1], m.NewList(vars, vn)))
              return false;
          }
          return m.Unify(term_arg, rt.term);
        }
      }
    } else if (std::cin.eof()) {
      pending.clear();
      return m.Unify(term_arg, MakeAtomCell(Atoms().end_of_file));
    }
    std::string line;
    if (!std::getline(std::cin, line)) {
      if (r.AtEnd()) {
        pending.clear();
        return m.Unify(term_arg, MakeAtomCell(Atoms().end_of_file));
      }
      text += "\n";
      continue;
    }
    text += line;
    text += "\n";
  }
}

// --- statistics --------------------------------------------------------------------

bool Statistics(Ctx& c) {
  Machine& m = M(c);
  Cell k = ArgCell(c, 0);
  AtomId key = NeedAtom(c, k);
  std::string_view n = Name(key);
  double cpu = static_cast<double>(std::clock()) / CLOCKS_PER_SEC;
  auto wall_ms = std::chrono::duration_cast<std::chrono::milliseconds>(
                     std::chrono::steady_clock::now() - m.start_time())
                     .count();
  if (n == "cputime" || n == "process_cputime") return UnifyArg(c, 1, MakeFloatCell(cpu));
  if (n == "inferences") return UnifyArg(c, 1, MakeIntCell(static_cast<int64_t>(m.inferences())));
  if (n == "runtime" || n == "system_time") {
    int64_t ms = static_cast<int64_t>(cpu * 1000);
    return UnifyArg(c, 1, m.NewList({MakeIntCell(ms), MakeIntCell(0)}, MakeAtomCell(Atoms().nil)));
  }
  if (n == "walltime" || n == "real_time") {
    return UnifyArg(c, 1,
                    m.NewList({MakeIntCell(wall_ms), MakeIntCell(0)}, MakeAtomCell(Atoms().nil)));
  }
  if (n == "epoch") return UnifyArg(c, 1, MakeFloatCell(static_cast<double>(std::time(nullptr))));
  if (n == "heapused" || n == "globalused" || n == "memory" || n == "stack") {
    return UnifyArg(c, 1, MakeIntCell(static_cast<int64_t>(m.heap().size() * sizeof(Cell))));
  }
  DomainErr(c, "statistics_key", k);
}

bool Succ(Ctx& c) {
  Cell x = ArgCell(c, 0);
  Cell y = ArgCell(c, 1);
  if (x.tag == kInt) {
    if (IntOf(x) < 0) TypeErr(c, "not_less_than_zero", x);
    if (y.tag != kRef && y.tag != kInt) TypeErr(c, "integer", y);
    if (IntOf(x) == INT64_MAX)
      M(c).ThrowError(M(c).NewCompound(Atoms().evaluation_error, {AtomC("int_overflow")}),
                      M(c).NewVar());
    return UnifyArg(c, 1, MakeIntCell(IntOf(x) + 1));
  }
  if (x.tag != kRef) TypeErr(c, "integer", x);
  if (y.tag == kRef) InstErr(c);
  if (y.tag != kInt) TypeErr(c, "integer", y);
  if (IntOf(y) < 0) TypeErr(c, "not_less_than_zero", y);
  if (IntOf(y) == 0) return false;
  return UnifyArg(c, 0, MakeIntCell(IntOf(y) - 1));
}

bool Plus(Ctx& c) {
  Cell x = ArgCell(c, 0), y = ArgCell(c, 1), z = ArgCell(c, 2);
  auto chk = [&](Cell v) {
    if (v.tag != kRef && v.tag != kInt) TypeErr(c, "integer", v);
  };
  chk(x);
  chk(y);
  chk(z);
  if (x.tag == kInt && y.tag == kInt) return UnifyArg(c, 2, MakeIntCell(IntOf(x) + IntOf(y)));
  if (x.tag == kInt && z.tag == kInt) return UnifyArg(c, 1, MakeIntCell(IntOf(z) - IntOf(x)));
  if (y.tag == kInt && z.tag == kInt) return UnifyArg(c, 0, MakeIntCell(IntOf(z) - IntOf(y)));
  InstErr(c);
}

bool IsList(const Machine& m, Cell l) {
  std::vector<Cell> items;
  Cell tail;
  return ListToVector(m, l, items, &tail);
}

// with_output_to/2's sink: string(S), atom(A), codes(Cs), chars(Cs).
bool CaptureResult(Ctx& c) {
  Machine& m = M(c);
  Cell sink = ArgCell(c, 0);
  std::string text = StringText(m.heap(), ArgCell(c, 1));
  if (sink.tag == kRef) InstErr(c);
  if (sink.tag == kStr && m.heap()[sink.value].aux == 1) {
    std::string_view kind = Name(AtomOf(m.heap()[sink.value]));
    Cell out = m.heap()[sink.value + 1];
    if (kind == "string") return m.Unify(out, PushString(m.heap(), text));
    if (kind == "atom") return m.Unify(out, AtomC(text));
    if (kind == "codes" || kind == "chars") {
      std::vector<Cell> items;
      for (size_t i = 0; i < text.size();) {
        size_t start = i;
        unsigned char ch = static_cast<unsigned char>(text[i]);
        int len = ch < 0x80 ? 1 : ch >= 0xF0 ? 4 : ch >= 0xE0 ? 3 : 2;
        uint32_t cp = len == 1 ? ch : ch & (0x3F >> (len - 1));
        for (int k = 1; k < len && i + k < text.size(); ++k)
          cp = (cp << 6) | (static_cast<unsigned char>(text[i + k]) & 0x3F);
        i += static_cast<size_t>(len);
        items.push_back(kind == "codes" ? MakeIntCell(cp) : AtomC(text.substr(start, i - start)));
      }
      return m.Unify(out, m.NewList(items, MakeAtomCell(Atoms().nil)));
    }
  }
  DomainErr(c, "output_sink", sink);
}

Outcome CurrentPredicate(Ctx& c) {
  Machine& m = M(c);
  Cell spec = ArgCell(c, 0);
  if (spec.tag != kRef && !(spec.tag == kStr && AtomOf(m.heap()[spec.value]) == Atoms().slash &&
                            m.heap()[spec.value].aux == 2)) {
    TypeErr(c, "predicate_indicator", spec);
  }
  if (spec.tag == kStr) {
    Cell n = m.Deref(m.heap()[spec.value + 1]);
    Cell a = m.Deref(m.heap()[spec.value + 2]);
    if ((n.tag != kRef && n.tag != kAtom) || (a.tag != kRef && a.tag != kInt))
      TypeErr(c, "predicate_indicator", spec);
  }
  if (c.first_call()) {
    std::vector<std::pair<AtomId, uint32_t>> found;
    for (Predicate* p : m.program()->AllPredicates()) {
      ClauseArray* arr = p->clauses.load();
      if (p->foreign.load() || p->control.load() != 0 || p->library.load()) continue;
      if ((arr != nullptr && arr->live > 0) || p->dynamic.load())
        found.emplace_back(p->name, p->arity);
    }
    c.redo_state() = std::make_pair(found, size_t{0});
  }
  auto& st =
      std::any_cast<std::pair<std::vector<std::pair<AtomId, uint32_t>>, size_t>&>(c.redo_state());
  if (st.second >= st.first.size()) return Outcome::kFail;
  auto [name, arity] = st.first[st.second++];
  bool last = st.second == st.first.size();
  Cell pi = m.NewCompound(Atoms().slash, {MakeAtomCell(name), MakeIntCell(arity)});
  if (UnifyArg(c, 0, pi)) return last ? Outcome::kTrue : Outcome::kRetry;
  return last ? Outcome::kFail : Outcome::kNext;
}

Outcome PredicateProperty(Ctx& c) {
  Machine& m = M(c);
  Cell head = ArgCell(c, 0);
  if (c.first_call()) {
    if (head.tag == kRef) return Outcome::kFail;  // enumeration of all predicates is not offered
    if (!IsCallableCell(head)) TypeErr(c, "callable", head);
    Predicate* p = PredOf(m, head, false);
    if (p == nullptr) return Outcome::kFail;
    std::vector<OwnedTerm> props;
    bool builtin = p->foreign.load() || p->control.load() != 0;
    ClauseArray* arr = p->clauses.load();
    uint32_t live = arr ? arr->live : 0;
    if (!builtin && live == 0 && !p->dynamic.load() && !p->defined.load()) return Outcome::kFail;
    props.push_back(OwnedTerm::Atom("defined"));
    props.push_back(OwnedTerm::Atom("visible"));
    if (builtin) props.push_back(OwnedTerm::Atom("built_in"));
    if (builtin) props.push_back(OwnedTerm::Atom("static"));
    if (!builtin) props.push_back(OwnedTerm::Atom(p->dynamic.load() ? "dynamic" : "static"));
    if (!builtin) props.push_back(OwnedTerm::Compound("number_of_clauses", {OwnedTerm::Int(live)}));
    if (p->tabled.load()) props.push_back(OwnedTerm::Atom("tabled"));
    if (p->multifile) props.push_back(OwnedTerm::Atom("multifile"));
    if (p->discontiguous) props.push_back(OwnedTerm::Atom("discontiguous"));
    c.redo_state() = std::make_pair(props, size_t{0});
  }
  auto& st = std::any_cast<std::pair<std::vector<OwnedTerm>, size_t>&>(c.redo_state());
  if (st.second >= st.first.size()) return Outcome::kFail;
  const OwnedTerm& prop = st.first[st.second++];
  bool last = st.second == st.first.size();
  if (UnifyArg(c, 1, CopyTermInto(prop.cells(), prop.root(), m.heap())))
    return last ? Outcome::kTrue : Outcome::kRetry;
  return last ? Outcome::kFail : Outcome::kNext;
}

}  // namespace

Cell FlagValueForApi(Machine& m, AtomId name) { return FlagValue(m, name); }

void RegisterCoreBuiltins(Program& prog) {
  // Control constructs.
  SetControl(prog, ",", 2, kCtlConj);
  SetControl(prog, ";", 2, kCtlDisj);
  SetControl(prog, "|", 2, kCtlDisj);
  SetControl(prog, "->", 2, kCtlIfThen);
  SetControl(prog, "*->", 2, kCtlSoftIf);
  SetControl(prog, "\\+", 1, kCtlNot);
  SetControl(prog, "not", 1, kCtlNot);
  for (uint32_t n = 1; n <= 8; ++n) SetControl(prog, "call", n, kCtlCall);
  SetControl(prog, "catch", 3, kCtlCatch);
  SetControl(prog, "findall", 3, kCtlFindall);
  SetControl(prog, "findall", 4, kCtlFindall4);
  SetControl(prog, "forall", 2, kCtlForall);
  SetControl(prog, "$cut", 1, kCtlCutTo);
  SetControl(prog, "$softcut", 1, kCtlSoftCut);
  SetControl(prog, "$catch_exit", 1, kCtlCatchExit);
  SetControl(prog, "$fa_collect", 2, kCtlCollect);
  SetControl(prog, "$tbl_add", 2, kCtlTableAdd);
  SetControl(prog, "$tbl_run", 1, kCtlTableRun);
  SetControl(prog, "true", 0, kCtlTrue);
  SetControl(prog, "otherwise", 0, kCtlTrue);
  SetControl(prog, "fail", 0, kCtlFail);
  SetControl(prog, "false", 0, kCtlFail);
  SetControl(prog, "!", 0, kCtlCut);
  SetControl(prog, "=", 2, kCtlUnify);
  SetControl(prog, "\\=", 2, kCtlNotUnify);
  SetControl(prog, "once", 1, kCtlOnce);
  SetControl(prog, "ignore", 1, kCtlIgnore);

  BuiltinRegistry r;
  auto det = [&](const char* name, uint32_t arity, DetFn fn) {
    r.AddDet(name, arity, std::move(fn));
  };
  auto nondet = [&](const char* name, uint32_t arity, NondetFn fn) {
    r.AddNondet(name, arity, std::move(fn));
  };

  det("throw", 1, [](Ctx& c) -> bool {
    Cell b = ArgCell(c, 0);
    if (b.tag == kRef) InstErr(c);
    M(c).ThrowBall(b);
  });

  // Type checks.
  det("var", 1, [](Ctx& c) { return ArgCell(c, 0).tag == kRef; });
  det("nonvar", 1, [](Ctx& c) { return ArgCell(c, 0).tag != kRef; });
  det("atom", 1, [](Ctx& c) { return ArgCell(c, 0).tag == kAtom; });
  det("number", 1, [](Ctx& c) {
    Cell a = ArgCell(c, 0);
    return a.tag == kInt || a.tag == kFloat;
  });
  det("integer", 1, [](Ctx& c) { return ArgCell(c, 0).tag == kInt; });
  det("float", 1, [](Ctx& c) { return ArgCell(c, 0).tag == kFloat; });
  det("atomic", 1, [](Ctx& c) {
    Cell a = ArgCell(c, 0);
    return a.tag == kAtom || a.tag == kInt || a.tag == kFloat || a.tag == kString;
  });
  det("compound", 1, [](Ctx& c) { return ArgCell(c, 0).tag == kStr; });
  det("callable", 1, [](Ctx& c) { return IsCallableCell(ArgCell(c, 0)); });
  det("is_list", 1, [](Ctx& c) { return IsList(M(c), M(c).args()[0]); });
  det("string", 1, [](Ctx& c) { return ArgCell(c, 0).tag == kString; });
  det("is_dict", 1, [](Ctx&) { return false; });
  det("is_assoc", 1,
      [](Ctx& c) { return ArgCell(c, 0).tag == kAtom && Name(AtomOf(ArgCell(c, 0))) == "t"; });
  det("ground", 1, [](Ctx& c) {
    std::vector<uint64_t> vars;
    TermVariables(M(c).heap(), M(c).args()[0], vars);
    return vars.empty();
  });

  // Comparison.
  det("==", 2, [](Ctx& c) { return M(c).Compare(M(c).args()[0], M(c).args()[1]) == 0; });
  det("\\==", 2, [](Ctx& c) { return M(c).Compare(M(c).args()[0], M(c).args()[1]) != 0; });
  det("@<", 2, [](Ctx& c) { return M(c).Compare(M(c).args()[0], M(c).args()[1]) < 0; });
  det("@>", 2, [](Ctx& c) { return M(c).Compare(M(c).args()[0], M(c).args()[1]) > 0; });
  det("@=<", 2, [](Ctx& c) { return M(c).Compare(M(c).args()[0], M(c).args()[1]) <= 0; });
  det("@>=", 2, [](Ctx& c) { return M(c).Compare(M(c).args()[0], M(c).args()[1]) >= 0; });
  det("compare", 3, [](Ctx& c) {
    Cell o = ArgCell(c, 0);
    if (o.tag != kRef) {
      if (o.tag != kAtom) TypeErr(c, "atom", o);
      std::string_view s = Name(AtomOf(o));
      if (s != "<" && s != ">" && s != "=") DomainErr(c, "order", o);
    }
    int r2 = M(c).Compare(M(c).args()[1], M(c).args()[2]);
    return UnifyArg(c, 0, AtomC(r2 < 0 ? "<" : r2 > 0 ? ">" : "="));
  });
  det("unify_with_occurs_check", 2, [](Ctx& c) {
    Program& p = *M(c).program();
    bool old = p.occurs_check.load();
    p.occurs_check.store(true);
    bool ok;
    try {
      ok = M(c).Unify(M(c).args()[0], M(c).args()[1]);
    } catch (...) {
      p.occurs_check.store(old);
      throw;
    }
    p.occurs_check.store(old);
    return ok;
  });

  // Arithmetic.
  det("is", 2, [](Ctx& c) { return UnifyArg(c, 0, NumCell(Eval(M(c), M(c).args()[1]))); });
  det("=:=", 2, [](Ctx& c) { return ArithCompare(c, 0); });
  det("=\\=", 2, [](Ctx& c) { return ArithCompare(c, 1); });
  det("<", 2, [](Ctx& c) { return ArithCompare(c, 2); });
  det(">", 2, [](Ctx& c) { return ArithCompare(c, 3); });
  det("=<", 2, [](Ctx& c) { return ArithCompare(c, 4); });
  det(">=", 2, [](Ctx& c) { return ArithCompare(c, 5); });
  det("succ", 2, Succ);
  det("plus", 3, Plus);

  // Terms.
  det("functor", 3, Functor);
  nondet("arg", 3, Arg);
  det("=..", 2, Univ);
  det("copy_term", 2, CopyTerm);
  det("term_variables", 2, TermVars);
  det("setarg", 3, [](Ctx& c) { return SetArg(c, true); });
  det("nb_setarg", 3, [](Ctx& c) { return SetArg(c, false); });
  det("numbervars", 3, NumberVars);

  // Global variables.
  det("nb_setval", 2, NbSetval);
  det("b_setval", 2, BSetval);
  det("nb_getval", 2, GetVal);
  det("b_getval", 2, GetVal);

  nondet("between", 3, Between);
  nondet("length", 2, Length);

  // Database.
  det("assert", 1, [](Ctx& c) { return Assert(c, true); });
  det("assertz", 1, [](Ctx& c) { return Assert(c, true); });
  det("asserta", 1, [](Ctx& c) { return Assert(c, false); });
  nondet("retract", 1, [](Ctx& c) { return ClauseStep(c, true); });
  nondet("clause", 2, [](Ctx& c) { return ClauseStep(c, false); });
  det("retractall", 1, RetractAll);
  det("abolish", 1, Abolish);
  det("dynamic", 1, [](Ctx& c) {
    ForEachPI(c, M(c).args()[0], [&](Predicate* p) {
      if (p->control.load() != 0 || p->foreign.load())
        PermErr(c, "modify", "static_procedure", PI(M(c), p));
      p->dynamic.store(true);
      p->defined.store(true);
    });
    return true;
  });
  det("discontiguous", 1, [](Ctx& c) {
    ForEachPI(c, M(c).args()[0], [](Predicate* p) { p->discontiguous = true; });
    return true;
  });
  det("multifile", 1, [](Ctx& c) {
    ForEachPI(c, M(c).args()[0], [](Predicate* p) { p->multifile = true; });
    return true;
  });
  det("table", 1, [](Ctx& c) {
    ForEachPI(c, M(c).args()[0], [](Predicate* p) { p->tabled.store(true); });
    return true;
  });
  det("abolish_all_tables", 0, [](Ctx&) { return true; });
  det("garbage_collect", 0, [](Ctx&) { return true; });

  // Flags and operators.
  nondet("current_prolog_flag", 2, CurrentFlag);
  det("set_prolog_flag", 2, SetFlag);
  det("create_prolog_flag", 3, [](Ctx& c) {
    Machine& m = M(c);
    AtomId f = NeedAtom(c, ArgCell(c, 0));
    std::lock_guard<std::mutex> lock(m.program()->flag_mu);
    m.program()->user_flags.insert_or_assign(f, OwnedTerm::Copy(TermRef(&m.heap(), m.args()[1])));
    return true;
  });
  det("op", 3, Op);
  nondet("current_op", 3, CurrentOp);

  // Output.
  auto writer = [&](const char* name, WriteOptions o, bool newline) {
    det(name, 1, [o, newline](Ctx& c) {
      std::string s = M(c).TermText(M(c).args()[0], o);
      if (newline) s.push_back('\n');
      Emit(c, false, s);
      return true;
    });
    det(name, 2, [o, newline](Ctx& c) {
      bool err = ToStderr(c, 0);
      std::string s = M(c).TermText(M(c).args()[1], o);
      if (newline) s.push_back('\n');
      Emit(c, err, s);
      return true;
    });
  };
  WriteOptions plain = Quoted(false);
  WriteOptions quoted = Quoted(true);
  WriteOptions canonical;
  canonical.quoted = true;
  canonical.ignore_ops = true;
  canonical.number_vars = false;
  writer("write", plain, false);
  writer("print", quoted, false);
  writer("writeln", plain, true);
  writer("writeq", quoted, false);
  writer("write_canonical", canonical, false);
  det("write_term", 2, [](Ctx& c) {
    WriteOptions o = ParseWriteOptions(c, M(c).args()[1]);
    Emit(c, false, M(c).TermText(M(c).args()[0], o));
    return true;
  });
  det("write_term", 3, [](Ctx& c) {
    bool err = ToStderr(c, 0);
    WriteOptions o = ParseWriteOptions(c, M(c).args()[2]);
    Emit(c, err, M(c).TermText(M(c).args()[1], o));
    return true;
  });
  det("nl", 0, [](Ctx& c) {
    Emit(c, false, "\n");
    return true;
  });
  det("nl", 1, [](Ctx& c) {
    Emit(c, ToStderr(c, 0), "\n");
    return true;
  });
  det("tab", 1, [](Ctx& c) {
    Num n = Eval(M(c), M(c).args()[0]);
    if (!n.is_int) TypeErr(c, "integer", NumCell(n));
    Emit(c, false, std::string(static_cast<size_t>(n.i < 0 ? 0 : n.i), ' '));
    return true;
  });
  det("tab", 2, [](Ctx& c) {
    bool err = ToStderr(c, 0);
    Num n = Eval(M(c), M(c).args()[1]);
    if (!n.is_int) TypeErr(c, "integer", NumCell(n));
    Emit(c, err, std::string(static_cast<size_t>(n.i < 0 ? 0 : n.i), ' '));
    return true;
  });
  det("put_char", 1, [](Ctx& c) {
    Cell a = ArgCell(c, 0);
    if (a.tag == kRef) InstErr(c);
    if (a.tag != kAtom) TypeErr(c, "character", a);
    Emit(c, false, Name(AtomOf(a)));
    return true;
  });
  det("flush_output", 0, [](Ctx& c) {
    M(c).Flush();
    return true;
  });
  det("flush_output", 1, [](Ctx& c) {
    M(c).Flush();
    return true;
  });
  det("$begin_capture", 0, [](Ctx& c) {
    c.BeginCapture();
    return true;
  });
  det("$end_capture", 1, [](Ctx& c) {
    std::string s = c.EndCapture();
    return UnifyArg(c, 0, PushString(M(c).heap(), s));
  });
  det("$capture_result", 2, CaptureResult);
  nondet("current_predicate", 1, CurrentPredicate);
  nondet("predicate_property", 2, PredicateProperty);
  det("read_term", 2, [](Ctx& c) { return ReadTermFromStdin(c, M(c).args()[0], M(c).args()[1]); });
  det("read", 1,
      [](Ctx& c) { return ReadTermFromStdin(c, M(c).args()[0], MakeAtomCell(Atoms().nil)); });

  det("halt", 0, [](Ctx& c) -> bool {
    M(c).SetHalt(0);
    throw PrologThrow{};
  });
  det("halt", 1, [](Ctx& c) -> bool {
    int64_t code = NeedInt(c, 0);
    M(c).SetHalt(static_cast<int>(code));
    throw PrologThrow{};
  });
  det("statistics", 2, Statistics);

  for (const auto& e : r.entries()) {
    Predicate* p = prog.Lookup(Intern(e.name), e.arity);
    p->det = e.det;
    p->nondet = e.nondet;
    p->foreign.store(true);
    p->defined.store(true);
  }
  const char* arith[] = {"is", "=:=", "=\\=", "<", ">", "=<", ">="};
  for (uint8_t k = 0; k < 7; ++k) prog.Lookup(Intern(arith[k]), 2)->arith.store(k == 0 ? 1 : k + 1);
}

}  // namespace somkb::engine::internal
