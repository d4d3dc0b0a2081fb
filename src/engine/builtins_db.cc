// SPDX-License-Identifier: BSD-3-Clause
//
// The database builtins: assert/retract/abolish/clause, declarations
// (dynamic, discontiguous, multifile, table) and predicate inspection.
#include <vector>

#include "engine/builtins_util.h"
#include "engine/term_copy.h"

namespace somkb::engine::internal {
namespace {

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

// Cells of term t, counting no further than `cap` (so a cyclic term, which
// AddClause refuses, stops the walk too).
size_t TermCells(const Machine& m, Cell t, size_t cap) {
  const Store& h = m.heap();
  std::vector<Cell> stack{t};
  size_t n = 0;
  while (!stack.empty() && n <= cap) {
    Cell x = Deref(h, stack.back());
    stack.pop_back();
    ++n;
    PollWork();
    if (x.tag == kString) {
      n += StringBlockSize(h[x.value].aux);
    } else if (x.tag == kStr) {
      const uint32_t arity = h[x.value].aux;
      for (uint32_t i = 0; i < arity; ++i) stack.push_back(h[x.value + 1 + i]);
    }
  }
  return n;
}

bool Assert(Ctx& c, bool at_end) {
  Machine& m = M(c);
  // The clause store is shared and outlives the query: what a query adds is
  // charged to its memory budget (compiled, a clause takes about twice its cells).
  if (!IsAcyclic(m.heap(), m.args()[0])) ReprErr(c, "cyclic_term");
  const size_t cap = m.options().limits.max_memory_bytes / (2 * sizeof(Cell)) + 1;
  const size_t clause_bytes = 2 * sizeof(Cell) * TermCells(m, m.args()[0], cap) + 256;
  m.Charge(clause_bytes);
  Cell head, body;
  ClauseParts(c, m.args()[0], &head, &body);
  if (!BodyCallable(m, body)) TypeErr(c, "callable", body);
  Predicate* p = PredOf(m, head, true);
  if (p->control.load() != 0 || p->foreign.load() ||
      (p->defined.load() && !p->dynamic.load() && !p->library.load())) {
    PermErr(c, "modify", "static_procedure", PI(m, p));
  }
  if (!p->defined.load()) p->dynamic.store(true);
  const ClauseError err = m.program()->AddClause(m.heap(), m.args()[0], at_end, false);
  switch (err.kind) {
    case ClauseError::Kind::kNone:
      m.AddProgramBytes(clause_bytes);
      return true;
    case ClauseError::Kind::kInstantiation:
      InstErr(c);
    case ClauseError::Kind::kNotCallable:
      TypeErr(c, "callable", err.culprit);
    case ClauseError::Kind::kCyclic:
      ReprErr(c, "cyclic_term");
    case ClauseError::Kind::kStaticProcedure:
      break;
  }
  PermErr(c, "modify", "static_procedure", PI(m, err.pred != nullptr ? err.pred : p));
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

void RegisterDbBuiltins(BuiltinRegistry& r) {
  FamilyTable t{r};
  // Database.
  t.change_det("assert", 1, [](Ctx& c) { return Assert(c, true); });
  t.change_det("assertz", 1, [](Ctx& c) { return Assert(c, true); });
  t.change_det("asserta", 1, [](Ctx& c) { return Assert(c, false); });
  t.change_nondet("retract", 1, [](Ctx& c) { return ClauseStep(c, true); });
  t.nondet("clause", 2, [](Ctx& c) { return ClauseStep(c, false); });
  t.change_det("retractall", 1, RetractAll);
  t.change_det("abolish", 1, Abolish);
  t.change_det("dynamic", 1, [](Ctx& c) {
    ForEachPI(c, M(c).args()[0], [&](Predicate* p) {
      if (p->control.load() != 0 || p->foreign.load())
        PermErr(c, "modify", "static_procedure", PI(M(c), p));
      p->dynamic.store(true);
      p->defined.store(true);
    });
    return true;
  });
  t.change_det("discontiguous", 1, [](Ctx& c) {
    ForEachPI(c, M(c).args()[0], [](Predicate* p) { p->discontiguous = true; });
    return true;
  });
  t.change_det("multifile", 1, [](Ctx& c) {
    ForEachPI(c, M(c).args()[0], [](Predicate* p) { p->multifile = true; });
    return true;
  });
  t.change_det("table", 1, [](Ctx& c) {
    ForEachPI(c, M(c).args()[0], [](Predicate* p) { p->tabled.store(true); });
    return true;
  });
  t.det("abolish_all_tables", 0, [](Ctx&) { return true; });
  t.det("garbage_collect", 0, [](Ctx&) { return true; });
  t.nondet("current_predicate", 1, CurrentPredicate);
  t.nondet("predicate_property", 2, PredicateProperty);
}

}  // namespace somkb::engine::internal
