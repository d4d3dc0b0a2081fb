// SPDX-License-Identifier: BSD-3-Clause
//
// Installs the core builtins: each family (builtins_control.cc, _terms,
// _db, _flags, _io) fills a registry with its own table; this file copies the
// rows into the program. Atoms/strings, format, sorting and the list library
// are in library/.
#include "engine/builtins.h"

#include "engine/atom_table.h"
#include "engine/builtins_util.h"

namespace somkb::engine::internal {

void RegisterCoreBuiltins(Program& prog) {
  BuiltinRegistry r;
  RegisterControlBuiltins(prog, r);
  RegisterTermBuiltins(r);
  RegisterDbBuiltins(r);
  RegisterFlagBuiltins(r);
  RegisterIoBuiltins(r);
  for (const auto& e : r.entries()) {
    Predicate* p = prog.Lookup(Intern(e.name), e.arity);
    p->det = e.det;
    p->nondet = e.nondet;
    p->foreign.store(true);
    p->defined.store(true);
  }
  // The solver evaluates these from clause templates (Predicate::arith).
  const char* arith[] = {"is", "=:=", "=\\=", "<", ">", "=<", ">="};
  for (uint8_t k = 0; k < 7; ++k) prog.Lookup(Intern(arith[k]), 2)->arith.store(k == 0 ? 1 : k + 1);
}

}  // namespace somkb::engine::internal
