// SPDX-License-Identifier: BSD-3-Clause
//
// Program-wide settings: Prolog flags, operators, global variables and
// statistics/2.
#include <chrono>
#include <ctime>
#include <mutex>

#include "engine/builtins_util.h"
#include "engine/term_copy.h"

namespace somkb::engine::internal {
namespace {

// --- globals --------------------------------------------------------------------

bool NbSetval(Ctx& c) {
  Machine& m = M(c);
  AtomId key = NeedAtom(c, ArgCell(c, 0));
  OwnedTerm value = OwnedTerm::Copy(TermRef(&m.heap(), m.args()[1]));
  m.bglobals().erase(key);
  if (m.options().isolated) {
    // An isolated query's globals are its own (QueryOptions::isolated).
    m.local_globals().insert_or_assign(key, std::move(value));
    return true;
  }
  PinAtom(key);  // the program's globals outlive the query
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
  if (auto local = m.local_globals().find(key); local != m.local_globals().end()) {
    value = local->second;
  } else {
    std::lock_guard<std::mutex> lock(m.program()->globals_mu);
    auto g = m.program()->globals.find(key);
    if (g == m.program()->globals.end()) ExistErr(c, "variable", k);
    value = g->second;
  }
  return UnifyArg(c, 1, CopyTermInto(value.cells(), value.root(), m.heap()));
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
  // SWI's key: atoms in the table now (those of finished queries are freed).
  if (n == "atoms") return UnifyArg(c, 1, MakeIntCell(static_cast<int64_t>(LiveAtomCount())));
  if (n == "epoch") return UnifyArg(c, 1, MakeFloatCell(static_cast<double>(std::time(nullptr))));
  if (n == "heapused" || n == "globalused" || n == "memory" || n == "stack") {
    return UnifyArg(c, 1, MakeIntCell(static_cast<int64_t>(m.heap().size() * sizeof(Cell))));
  }
  DomainErr(c, "statistics_key", k);
}

}  // namespace

void RegisterFlagBuiltins(BuiltinRegistry& r) {
  FamilyTable t{r};
  // Global variables.
  t.det("nb_setval", 2, NbSetval);
  t.det("b_setval", 2, BSetval);
  t.det("nb_getval", 2, GetVal);
  t.det("b_getval", 2, GetVal);
  // Flags and operators.
  t.nondet("current_prolog_flag", 2, CurrentFlag);
  t.change_det("set_prolog_flag", 2, SetFlag);
  t.change_det("create_prolog_flag", 3, [](Ctx& c) {
    Machine& m = M(c);
    AtomId f = NeedAtom(c, ArgCell(c, 0));
    PinAtom(f);
    std::lock_guard<std::mutex> lock(m.program()->flag_mu);
    m.program()->user_flags.insert_or_assign(f, OwnedTerm::Copy(TermRef(&m.heap(), m.args()[1])));
    return true;
  });
  t.change_det("op", 3, Op);
  t.nondet("current_op", 3, CurrentOp);
  t.det("statistics", 2, Statistics);
}

}  // namespace somkb::engine::internal

namespace somkb::engine::internal {

Cell FlagValueForApi(Machine& m, AtomId name) { return FlagValue(m, name); }

}  // namespace somkb::engine::internal
