// SPDX-License-Identifier: BSD-3-Clause
//
// C++ fast paths of lists.pl: sum, maximum and minimum of a proper list of
// numbers. They fail (and lists.pl falls back to arithmetic in Prolog, which
// also evaluates expressions and raises the ISO errors) on anything else.
#include <cstdint>
#include <vector>

#include "engine/library/library_internal.h"
#include "engine/library/text.h"

namespace somkb::engine::library {
namespace {

bool NumbersOf(TermRef list, std::vector<TermRef>* items) {
  if (WalkList(list, items) != ListShape::kProper) return false;
  for (TermRef e : *items) {
    if (!e.IsNumber()) return false;
  }
  return true;
}

// '$sum_numbers'(+List, -Sum)
bool SumNumbers(CallContext& c) {
  std::vector<TermRef> items;
  if (!NumbersOf(c.Arg(0), &items)) return false;
  int64_t isum = 0;
  double fsum = 0;
  bool is_float = false;
  for (TermRef e : items) {
    if (e.IsFloat()) {
      if (!is_float) fsum = static_cast<double>(isum);
      is_float = true;
      fsum += e.FloatValue();
    } else if (is_float) {
      fsum += static_cast<double>(e.IntValue());
    } else if (__builtin_add_overflow(isum, e.IntValue(), &isum)) {
      return false;  // Prolog arithmetic raises the overflow error
    }
  }
  return c.UnifyArg(1, is_float ? c.MakeFloat(fsum) : c.MakeInt(isum));
}

// Compares two numbers as max/2 and min/2 of is/2 do: by value.
int NumCompare(TermRef a, TermRef b) {
  if (a.IsInt() && b.IsInt()) {
    return a.IntValue() < b.IntValue() ? -1 : a.IntValue() > b.IntValue() ? 1 : 0;
  }
  double x = a.NumberValue(), y = b.NumberValue();
  return x < y ? -1 : x > y ? 1 : 0;
}

bool Extreme(CallContext& c, int sign) {
  std::vector<TermRef> items;
  if (!NumbersOf(c.Arg(0), &items) || items.empty()) return false;
  TermRef best = items[0];
  for (size_t i = 1; i < items.size(); ++i) {
    int r = NumCompare(items[i], best);
    // On a tie between an integer and a float the float wins (as max/2 in SWI).
    if (r * sign > 0 || (r == 0 && items[i].IsFloat() && best.IsInt())) best = items[i];
  }
  return c.UnifyArg(1, best);
}

bool MaxNumbers(CallContext& c) { return Extreme(c, 1); }
bool MinNumbers(CallContext& c) { return Extreme(c, -1); }

}  // namespace

void RegisterListBuiltins(BuiltinRegistry& r) {
  r.AddDet("$sum_numbers", 2, SumNumbers);
  r.AddDet("$max_numbers", 2, MaxNumbers);
  r.AddDet("$min_numbers", 2, MinNumbers);
}

}  // namespace somkb::engine::library
