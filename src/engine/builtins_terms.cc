// SPDX-License-Identifier: BSD-3-Clause
//
// The term builtins: type checks, standard-order comparison, arithmetic
// comparison, term construction and inspection, between/3 and length/2.
#include <cstdint>
#include <utility>

#include "engine/arith.h"
#include "engine/builtins_util.h"
#include "engine/term_copy.h"

namespace somkb::engine::internal {
namespace {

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
      // Three cells per element and its variable in `fresh`, on top of what the query holds.
      if (static_cast<uint64_t>(extra) > m.options().limits.max_memory_bytes / sizeof(Cell))
        m.ThrowResource(Atoms().memory);
      m.Charge(static_cast<size_t>(extra) * 4 * sizeof(Cell));
      std::vector<Cell> fresh;
      fresh.reserve(static_cast<size_t>(extra));
      m.heap().reserve(m.heap().size() + 4 * static_cast<size_t>(extra));
      for (int64_t i = 0; i < extra; ++i) {
        PollWork();  // length(L, 1000000) makes its million variables in here
        fresh.push_back(m.NewVar());
      }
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
  // Each answer builds k cells: polled, as no inference is made in here.
  PollWork(static_cast<uint64_t>(k) / 4);
  std::vector<Cell> fresh;
  for (int64_t i = 0; i < k; ++i) {
    PollWork();
    fresh.push_back(m.NewVar());
  }
  if (!m.Unify(tail, m.NewList(fresh, MakeAtomCell(Atoms().nil)))) return Outcome::kFail;
  if (!m.Unify(m.args()[1], MakeIntCell(static_cast<int64_t>(items.size()) + k)))
    return Outcome::kFail;
  return Outcome::kRetry;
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

}  // namespace

namespace {

void RegisterTypeChecks(FamilyTable& t) {
  t.det("var", 1, [](Ctx& c) { return ArgCell(c, 0).tag == kRef; });
  t.det("nonvar", 1, [](Ctx& c) { return ArgCell(c, 0).tag != kRef; });
  t.det("atom", 1, [](Ctx& c) { return ArgCell(c, 0).tag == kAtom; });
  t.det("number", 1, [](Ctx& c) {
    Cell a = ArgCell(c, 0);
    return a.tag == kInt || a.tag == kFloat;
  });
  t.det("integer", 1, [](Ctx& c) { return ArgCell(c, 0).tag == kInt; });
  t.det("float", 1, [](Ctx& c) { return ArgCell(c, 0).tag == kFloat; });
  t.det("atomic", 1, [](Ctx& c) {
    Cell a = ArgCell(c, 0);
    return a.tag == kAtom || a.tag == kInt || a.tag == kFloat || a.tag == kString;
  });
  t.det("compound", 1, [](Ctx& c) { return ArgCell(c, 0).tag == kStr; });
  t.det("callable", 1, [](Ctx& c) { return IsCallableCell(ArgCell(c, 0)); });
  t.det("is_list", 1, [](Ctx& c) { return IsList(M(c), M(c).args()[0]); });
  t.det("string", 1, [](Ctx& c) { return ArgCell(c, 0).tag == kString; });
  t.det("is_dict", 1, [](Ctx&) { return false; });
  t.det("is_assoc", 1,
        [](Ctx& c) { return ArgCell(c, 0).tag == kAtom && Name(AtomOf(ArgCell(c, 0))) == "t"; });
  t.det("ground", 1, [](Ctx& c) {
    std::vector<uint64_t> vars;
    TermVariables(M(c).heap(), M(c).args()[0], vars);
    return vars.empty();
  });
}

void RegisterComparison(FamilyTable& t) {
  t.det("==", 2, [](Ctx& c) { return M(c).Compare(M(c).args()[0], M(c).args()[1]) == 0; });
  t.det("\\==", 2, [](Ctx& c) { return M(c).Compare(M(c).args()[0], M(c).args()[1]) != 0; });
  t.det("@<", 2, [](Ctx& c) { return M(c).Compare(M(c).args()[0], M(c).args()[1]) < 0; });
  t.det("@>", 2, [](Ctx& c) { return M(c).Compare(M(c).args()[0], M(c).args()[1]) > 0; });
  t.det("@=<", 2, [](Ctx& c) { return M(c).Compare(M(c).args()[0], M(c).args()[1]) <= 0; });
  t.det("@>=", 2, [](Ctx& c) { return M(c).Compare(M(c).args()[0], M(c).args()[1]) >= 0; });
  t.det("compare", 3, [](Ctx& c) {
    Cell o = ArgCell(c, 0);
    if (o.tag != kRef) {
      if (o.tag != kAtom) TypeErr(c, "atom", o);
      std::string_view s = Name(AtomOf(o));
      if (s != "<" && s != ">" && s != "=") DomainErr(c, "order", o);
    }
    int r2 = M(c).Compare(M(c).args()[1], M(c).args()[2]);
    return UnifyArg(c, 0, AtomC(r2 < 0 ? "<" : r2 > 0 ? ">" : "="));
  });
  t.det("unify_with_occurs_check", 2,
        [](Ctx& c) { return M(c).UnifyWithOccursCheck(M(c).args()[0], M(c).args()[1]); });
  t.det("acyclic_term", 1, [](Ctx& c) { return IsAcyclic(M(c).heap(), M(c).args()[0]); });
  t.det("cyclic_term", 1, [](Ctx& c) { return !IsAcyclic(M(c).heap(), M(c).args()[0]); });
}

void RegisterArithmetic(FamilyTable& t) {
  t.det("is", 2, [](Ctx& c) { return UnifyArg(c, 0, NumCell(Eval(M(c), M(c).args()[1]))); });
  t.det("=:=", 2, [](Ctx& c) { return ArithCompare(c, 0); });
  t.det("=\\=", 2, [](Ctx& c) { return ArithCompare(c, 1); });
  t.det("<", 2, [](Ctx& c) { return ArithCompare(c, 2); });
  t.det(">", 2, [](Ctx& c) { return ArithCompare(c, 3); });
  t.det("=<", 2, [](Ctx& c) { return ArithCompare(c, 4); });
  t.det(">=", 2, [](Ctx& c) { return ArithCompare(c, 5); });
  t.det("succ", 2, Succ);
  t.det("plus", 3, Plus);
}

void RegisterTermConstruction(FamilyTable& t) {
  t.det("functor", 3, Functor);
  t.nondet("arg", 3, Arg);
  t.det("=..", 2, Univ);
  t.det("copy_term", 2, CopyTerm);
  t.det("term_variables", 2, TermVars);
  t.det("setarg", 3, [](Ctx& c) { return SetArg(c, true); });
  t.det("nb_setarg", 3, [](Ctx& c) { return SetArg(c, false); });
  t.det("numbervars", 3, NumberVars);

  t.nondet("between", 3, Between);
  t.nondet("length", 2, Length);
}

}  // namespace

void RegisterTermBuiltins(BuiltinRegistry& r) {
  FamilyTable t{r};
  RegisterTypeChecks(t);
  RegisterComparison(t);
  RegisterArithmetic(t);
  RegisterTermConstruction(t);
}

}  // namespace somkb::engine::internal
