// SPDX-License-Identifier: BSD-3-Clause
//
// Arithmetic evaluation (is/2 and comparison) with ISO errors. Integers are
// int64: an overflowing result raises evaluation_error(int_overflow).
#pragma once

#include <cstdint>

#include "engine/cells.h"

namespace somkb::engine::internal {

class Machine;
struct Clause;

struct Num {
  bool is_int = true;
  int64_t i = 0;
  double f = 0;
  double AsDouble() const { return is_int ? static_cast<double>(i) : f; }
};

// Evaluates the expression t; throws ISO errors through the machine.
Num Eval(Machine& m, Cell t);
// Evaluates the template t of clause c (variables in the environment at heap
// index env) without building it: the fast path of is/2 and comparisons
// written in clause bodies. Same results and errors as Eval on the built term.
Num EvalTemplate(Machine& m, const Clause& c, Cell t, uint64_t env);
// Compares two numbers: <0, 0, >0.
int CompareNum(const Num& a, const Num& b);
Cell NumCell(const Num& n);

}  // namespace somkb::engine::internal
