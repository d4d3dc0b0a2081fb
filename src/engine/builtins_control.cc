// SPDX-License-Identifier: BSD-3-Clause
//
// The control constructs, which the solver runs itself (Predicate::control),
// and throw/1 and halt/0,1.
#include <cstdint>

#include "engine/builtins_util.h"

namespace somkb::engine::internal {
namespace {

// Name, arity and the solver's id of each control construct.
struct ControlRow {
  const char* name;
  uint32_t arity;
  Control id;
};
constexpr ControlRow kControls[] = {
    {",", 2, kCtlConj},
    {";", 2, kCtlDisj},
    {"|", 2, kCtlDisj},
    {"->", 2, kCtlIfThen},
    {"*->", 2, kCtlSoftIf},
    {"\\+", 1, kCtlNot},
    {"not", 1, kCtlNot},
    {"catch", 3, kCtlCatch},
    {"findall", 3, kCtlFindall},
    {"findall", 4, kCtlFindall4},
    {"forall", 2, kCtlForall},
    {"$cut", 1, kCtlCutTo},
    {"$softcut", 1, kCtlSoftCut},
    {"$catch_exit", 1, kCtlCatchExit},
    {"$fa_collect", 2, kCtlCollect},
    {"$tbl_add", 2, kCtlTableAdd},
    {"$tbl_run", 1, kCtlTableRun},
    {"true", 0, kCtlTrue},
    {"otherwise", 0, kCtlTrue},
    {"fail", 0, kCtlFail},
    {"false", 0, kCtlFail},
    {"!", 0, kCtlCut},
    {"=", 2, kCtlUnify},
    {"\\=", 2, kCtlNotUnify},
    {"once", 1, kCtlOnce},
    {"ignore", 1, kCtlIgnore},
};

}  // namespace

void RegisterControlBuiltins(Program& prog, BuiltinRegistry& r) {
  FamilyTable t{r};
  for (const ControlRow& row : kControls) {
    Predicate* p = prog.Lookup(Intern(row.name), row.arity);
    p->control.store(row.id);
    p->defined.store(true);
  }
  for (uint32_t n = 1; n <= 8; ++n) {
    Predicate* p = prog.Lookup(Intern("call"), n);
    p->control.store(kCtlCall);
    p->defined.store(true);
  }
  t.det("throw", 1, [](Ctx& c) -> bool {
    Cell b = ArgCell(c, 0);
    if (b.tag == kRef) InstErr(c);
    M(c).ThrowBall(b);
  });
  t.det("halt", 0, [](Ctx& c) -> bool {
    M(c).SetHalt(0);
    throw PrologThrow{};
  });
  t.det("halt", 1, [](Ctx& c) -> bool {
    int64_t code = NeedInt(c, 0);
    M(c).SetHalt(static_cast<int>(code));
    throw PrologThrow{};
  });
}

}  // namespace somkb::engine::internal
