// SPDX-License-Identifier: BSD-3-Clause
#include "engine/arith.h"

#include <cmath>
#include <limits>
#include <random>
#include <string_view>

#include "engine/atom_table.h"
#include "engine/machine.h"
#include "engine/program.h"

namespace somkb::engine::internal {
namespace {

[[noreturn]] void EvalError(Machine& m, const char* what) {
  m.ThrowError(m.NewCompound(Atoms().evaluation_error, {MakeAtomCell(Intern(what))}), m.NewVar());
}
[[noreturn]] void TypeErr(Machine& m, AtomId type, Cell culprit) {
  m.ThrowError(m.NewCompound(Atoms().type_error, {MakeAtomCell(type), culprit}), m.NewVar());
}
[[noreturn]] void NotEvaluable(Machine& m, AtomId name, uint32_t arity) {
  Cell pi = m.NewCompound(Atoms().slash, {MakeAtomCell(name), MakeIntCell(arity)});
  TypeErr(m, Atoms().evaluable, pi);
}

int64_t NeedInt(Machine& m, const Num& n) {
  if (!n.is_int) TypeErr(m, Atoms().integer, MakeFloatCell(n.f));
  return n.i;
}

Num I(int64_t v) { return Num{true, v, 0}; }
Num F(Machine& m, double v) {
  if (std::isnan(v)) EvalError(m, "undefined");
  if (std::isinf(v)) EvalError(m, "float_overflow");
  return Num{false, 0, v};
}

Num ToInteger(Machine& m, double v) {
  if (std::isnan(v) || std::isinf(v) || v >= 9.2233720368547758e18 || v < -9.2233720368547758e18) {
    EvalError(m, "int_overflow");
  }
  return I(static_cast<int64_t>(v));
}

// Evaluation recurses in C++ once per nesting level (>100 bytes of stack
// each); deeper expressions raise resource_error(memory) instead of
// overflowing the stack of a thread with 2 MB or more.
constexpr int kMaxEvalDepth = 10000;

thread_local std::mt19937_64 rng{std::random_device{}()};

Num Eval0(Machine& m, AtomId name) {
  std::string_view s = Name(name);
  if (s == "pi") return Num{false, 0, M_PI};
  if (s == "e") return Num{false, 0, M_E};
  if (s == "inf" || s == "infinite") return Num{false, 0, std::numeric_limits<double>::infinity()};
  if (s == "nan") return Num{false, 0, std::numeric_limits<double>::quiet_NaN()};
  if (s == "epsilon") return Num{false, 0, std::numeric_limits<double>::epsilon()};
  if (s == "max_tagged_integer") return I((int64_t{1} << 60) - 1);
  if (s == "min_tagged_integer") return I(-(int64_t{1} << 60));
  if (s == "random") return I(static_cast<int64_t>(rng() >> 1));
  if (s == "random_float")
    return Num{false, 0, std::uniform_real_distribution<double>(0.0, 1.0)(rng)};
  if (s == "cputime") {
    return Num{false, 0, static_cast<double>(std::clock()) / CLOCKS_PER_SEC};
  }
  if (s == "realtime") return I(static_cast<int64_t>(std::time(nullptr)));
  if (s == "max_integer") return I(std::numeric_limits<int64_t>::max());
  if (s == "min_integer") return I(std::numeric_limits<int64_t>::min());
  if (s == "[]") TypeErr(m, Atoms().evaluable, MakeAtomCell(name));
  NotEvaluable(m, name, 0);
}

Num Eval1(Machine& m, AtomId name, const Num& x) {
  std::string_view s = Name(name);
  if (s == "-") {
    if (x.is_int) {
      if (x.i == std::numeric_limits<int64_t>::min()) EvalError(m, "int_overflow");
      return I(-x.i);
    }
    return Num{false, 0, -x.f};
  }
  if (s == "+") return x;
  if (s == "abs") {
    if (x.is_int) {
      if (x.i == std::numeric_limits<int64_t>::min()) EvalError(m, "int_overflow");
      return I(x.i < 0 ? -x.i : x.i);
    }
    return Num{false, 0, std::fabs(x.f)};
  }
  if (s == "sign") {
    if (x.is_int) return I(x.i > 0 ? 1 : x.i < 0 ? -1 : 0);
    return Num{false, 0, x.f > 0 ? 1.0 : x.f < 0 ? -1.0 : 0.0};
  }
  if (s == "min" || s == "max") NotEvaluable(m, name, 1);
  if (s == "sqrt") {
    if (x.AsDouble() < 0) EvalError(m, "undefined");
    return F(m, std::sqrt(x.AsDouble()));
  }
  if (s == "sin") return F(m, std::sin(x.AsDouble()));
  if (s == "cos") return F(m, std::cos(x.AsDouble()));
  if (s == "tan") return F(m, std::tan(x.AsDouble()));
  if (s == "cot") {
    double t = std::tan(x.AsDouble());
    if (t == 0) EvalError(m, "zero_divisor");
    return F(m, 1.0 / t);
  }
  if (s == "asin") {
    if (std::fabs(x.AsDouble()) > 1) EvalError(m, "undefined");
    return F(m, std::asin(x.AsDouble()));
  }
  if (s == "acos") {
    if (std::fabs(x.AsDouble()) > 1) EvalError(m, "undefined");
    return F(m, std::acos(x.AsDouble()));
  }
  if (s == "atan") return F(m, std::atan(x.AsDouble()));
  if (s == "sinh") return F(m, std::sinh(x.AsDouble()));
  if (s == "cosh") return F(m, std::cosh(x.AsDouble()));
  if (s == "tanh") return F(m, std::tanh(x.AsDouble()));
  if (s == "asinh") return F(m, std::asinh(x.AsDouble()));
  if (s == "acosh") return F(m, std::acosh(x.AsDouble()));
  if (s == "atanh") return F(m, std::atanh(x.AsDouble()));
  if (s == "exp") return F(m, std::exp(x.AsDouble()));
  if (s == "log") {
    if (x.AsDouble() <= 0) {
      if (x.is_int || x.f == 0) EvalError(m, "undefined");
      EvalError(m, "undefined");
    }
    return F(m, std::log(x.AsDouble()));
  }
  if (s == "log2") {
    if (x.AsDouble() <= 0) EvalError(m, "undefined");
    return F(m, std::log2(x.AsDouble()));
  }
  if (s == "float") return F(m, x.AsDouble());
  if (s == "integer") {
    if (x.is_int) return x;
    return ToInteger(m, std::round(x.f));
  }
  if (s == "float_integer_part") return F(m, std::trunc(x.AsDouble()));
  if (s == "float_fractional_part") {
    double d = x.AsDouble();
    return F(m, d - std::trunc(d));
  }
  if (s == "truncate") return x.is_int ? x : ToInteger(m, std::trunc(x.f));
  if (s == "round") return x.is_int ? x : ToInteger(m, std::round(x.f));
  if (s == "ceiling") return x.is_int ? x : ToInteger(m, std::ceil(x.f));
  if (s == "floor") return x.is_int ? x : ToInteger(m, std::floor(x.f));
  if (s == "\\") return I(~NeedInt(m, x));
  if (s == "msb") {
    int64_t v = NeedInt(m, x);
    if (v <= 0) TypeErr(m, Intern("positive_integer"), MakeIntCell(v));
    return I(63 - __builtin_clzll(static_cast<uint64_t>(v)));
  }
  if (s == "lsb") {
    int64_t v = NeedInt(m, x);
    if (v <= 0) TypeErr(m, Intern("positive_integer"), MakeIntCell(v));
    return I(__builtin_ctzll(static_cast<uint64_t>(v)));
  }
  if (s == "popcount") return I(__builtin_popcountll(static_cast<uint64_t>(NeedInt(m, x))));
  if (s == "random") {
    int64_t v = NeedInt(m, x);
    if (v <= 0) EvalError(m, "undefined");
    return I(static_cast<int64_t>(rng() % static_cast<uint64_t>(v)));
  }
  if (s == "random_float")
    return Num{false, 0, std::uniform_real_distribution<double>(0.0, 1.0)(rng)};
  if (s == "succ") {
    int64_t v = NeedInt(m, x);
    if (__builtin_add_overflow(v, 1, &v)) EvalError(m, "int_overflow");
    return I(v);
  }
  NotEvaluable(m, name, 1);
}

int64_t FloorDiv(int64_t a, int64_t b) {
  int64_t q = a / b;
  if ((a % b != 0) && ((a < 0) != (b < 0))) --q;
  return q;
}

Num IntPow(Machine& m, int64_t base, int64_t exp) {
  if (exp < 0) {
    if (base == 1) return I(1);
    if (base == -1) return I(exp % 2 == 0 ? 1 : -1);
    if (base == 0) EvalError(m, "zero_divisor");
    TypeErr(m, Atoms().float_, MakeIntCell(base));
  }
  int64_t result = 1;
  int64_t b = base;
  while (exp > 0) {
    if (exp & 1) {
      if (__builtin_mul_overflow(result, b, &result)) EvalError(m, "int_overflow");
    }
    exp >>= 1;
    if (exp > 0 && __builtin_mul_overflow(b, b, &b)) EvalError(m, "int_overflow");
  }
  return I(result);
}

Num Eval2(Machine& m, AtomId name, const Num& x, const Num& y) {
  std::string_view s = Name(name);
  bool ints = x.is_int && y.is_int;
  if (s == "+") {
    if (ints) {
      int64_t r;
      if (__builtin_add_overflow(x.i, y.i, &r)) EvalError(m, "int_overflow");
      return I(r);
    }
    return F(m, x.AsDouble() + y.AsDouble());
  }
  if (s == "-") {
    if (ints) {
      int64_t r;
      if (__builtin_sub_overflow(x.i, y.i, &r)) EvalError(m, "int_overflow");
      return I(r);
    }
    return F(m, x.AsDouble() - y.AsDouble());
  }
  if (s == "*") {
    if (ints) {
      int64_t r;
      if (__builtin_mul_overflow(x.i, y.i, &r)) EvalError(m, "int_overflow");
      return I(r);
    }
    return F(m, x.AsDouble() * y.AsDouble());
  }
  if (s == "/") {
    if (ints) {
      if (y.i == 0) EvalError(m, "zero_divisor");
      if (y.i == -1 && x.i == std::numeric_limits<int64_t>::min()) EvalError(m, "int_overflow");
      if (x.i % y.i == 0) return I(x.i / y.i);
      return F(m, static_cast<double>(x.i) / static_cast<double>(y.i));
    }
    if (y.AsDouble() == 0.0) EvalError(m, "zero_divisor");
    return F(m, x.AsDouble() / y.AsDouble());
  }
  if (s == "//") {
    int64_t a = NeedInt(m, x), b = NeedInt(m, y);
    if (b == 0) EvalError(m, "zero_divisor");
    if (b == -1 && a == std::numeric_limits<int64_t>::min()) EvalError(m, "int_overflow");
    return I(a / b);
  }
  if (s == "mod") {
    int64_t a = NeedInt(m, x), b = NeedInt(m, y);
    if (b == 0) EvalError(m, "zero_divisor");
    if (b == -1) return I(0);
    int64_t r = a % b;
    if (r != 0 && ((r < 0) != (b < 0))) r += b;
    return I(r);
  }
  if (s == "rem") {
    int64_t a = NeedInt(m, x), b = NeedInt(m, y);
    if (b == 0) EvalError(m, "zero_divisor");
    if (b == -1) return I(0);
    return I(a % b);
  }
  if (s == "div") {
    int64_t a = NeedInt(m, x), b = NeedInt(m, y);
    if (b == 0) EvalError(m, "zero_divisor");
    if (b == -1 && a == std::numeric_limits<int64_t>::min()) EvalError(m, "int_overflow");
    return I(FloorDiv(a, b));
  }
  if (s == "min") return CompareNum(x, y) <= 0 ? x : y;
  if (s == "max") return CompareNum(x, y) >= 0 ? x : y;
  if (s == "gcd") {
    int64_t a = NeedInt(m, x), b = NeedInt(m, y);
    if (a == std::numeric_limits<int64_t>::min() || b == std::numeric_limits<int64_t>::min()) {
      EvalError(m, "int_overflow");
    }
    a = a < 0 ? -a : a;
    b = b < 0 ? -b : b;
    while (b != 0) {
      int64_t t = a % b;
      a = b;
      b = t;
    }
    return I(a);
  }
  if (s == "atan2" || s == "atan") {
    if (x.AsDouble() == 0 && y.AsDouble() == 0 && s == "atan2") EvalError(m, "undefined");
    return F(m, std::atan2(x.AsDouble(), y.AsDouble()));
  }
  if (s == "copysign") return F(m, std::copysign(x.AsDouble(), y.AsDouble()));
  if (s == "**") {
    if (ints && y.i >= 0) return IntPow(m, x.i, y.i);
    if (ints && (x.i == 1 || x.i == -1)) return IntPow(m, x.i, y.i);
    if (x.AsDouble() == 0 && y.AsDouble() < 0) EvalError(m, "zero_divisor");
    return F(m, std::pow(x.AsDouble(), y.AsDouble()));
  }
  if (s == "^") {
    if (ints) return IntPow(m, x.i, y.i);
    if (x.AsDouble() == 0 && y.AsDouble() < 0) EvalError(m, "zero_divisor");
    if (x.AsDouble() < 0 && std::trunc(y.AsDouble()) != y.AsDouble()) EvalError(m, "undefined");
    return F(m, std::pow(x.AsDouble(), y.AsDouble()));
  }
  if (s == "log") {
    if (x.AsDouble() <= 0 || y.AsDouble() <= 0) EvalError(m, "undefined");
    double d = std::log(x.AsDouble());
    if (d == 0) EvalError(m, "zero_divisor");
    return F(m, std::log(y.AsDouble()) / d);
  }
  if (s == ">>") {
    int64_t a = NeedInt(m, x), b = NeedInt(m, y);
    if (b >= 64) return I(a < 0 ? -1 : 0);
    if (b < 0) return Eval2(m, Intern("<<"), x, I(-b));
    return I(a >> b);
  }
  if (s == "<<") {
    int64_t a = NeedInt(m, x), b = NeedInt(m, y);
    if (b < 0) return Eval2(m, Intern(">>"), x, I(-b));
    if (b >= 63 || (a != 0 && (a > (std::numeric_limits<int64_t>::max() >> b) ||
                               a < (std::numeric_limits<int64_t>::min() >> b)))) {
      EvalError(m, "int_overflow");
    }
    return I(static_cast<int64_t>(static_cast<uint64_t>(a) << b));
  }
  if (s == "/\\") return I(NeedInt(m, x) & NeedInt(m, y));
  if (s == "\\/") return I(NeedInt(m, x) | NeedInt(m, y));
  if (s == "xor") return I(NeedInt(m, x) ^ NeedInt(m, y));
  if (s == "truncate") NotEvaluable(m, name, 2);
  if (s == "cmpflags") NotEvaluable(m, name, 2);
  NotEvaluable(m, name, 2);
}

// Integer fast paths for the common binary operations, by atom id instead of
// Eval2's name comparisons; false leaves the case (errors, overflow, rare
// operators) to Eval2.
struct FastOps {
  AtomId mod = Intern("mod"), idiv = Intern("//"), shr = Intern(">>"), band = Intern("/\\"),
         bor = Intern("\\/");
};
const FastOps& Fast() {
  static const FastOps ops;
  return ops;
}

bool FastInt2(AtomId name, int64_t a, int64_t b, int64_t* r) {
  const WellKnownAtoms& A = Atoms();
  if (name == A.plus) return !__builtin_add_overflow(a, b, r);
  if (name == A.minus) return !__builtin_sub_overflow(a, b, r);
  if (name == A.star) return !__builtin_mul_overflow(a, b, r);
  const FastOps& ops = Fast();
  if (name == ops.mod) {
    if (b == 0 || b == -1) return false;
    *r = a % b;
    if (*r != 0 && ((*r < 0) != (b < 0))) *r += b;
    return true;
  }
  if (name == ops.idiv) {
    if (b == 0 || b == -1) return false;
    *r = a / b;
    return true;
  }
  if (name == ops.shr) {
    if (b < 0 || b >= 64) return false;
    *r = a >> b;
    return true;
  }
  if (name == ops.band) {
    *r = a & b;
    return true;
  }
  if (name == ops.bor) {
    *r = a | b;
    return true;
  }
  return false;
}

Num Apply2(Machine& m, AtomId name, const Num& x, const Num& y) {
  int64_t r;
  if (x.is_int && y.is_int && FastInt2(name, x.i, y.i, &r)) return I(r);
  return Eval2(m, name, x, y);
}

Num EvalDepth(Machine& m, Cell t, int depth) {
  const Store& h = m.heap();
  t = Deref(h, t);
  switch (t.tag) {
    case kInt:
      return I(IntOf(t));
    case kFloat:
      return Num{false, 0, FloatOf(t)};
    case kRef:
      m.ThrowError(MakeAtomCell(Atoms().instantiation_error), m.NewVar());
    case kAtom:
      return Eval0(m, AtomOf(t));
    case kString: {
      std::string s = StringText(h, t);
      if (s.size() == 1) return I(static_cast<unsigned char>(s[0]));
      TypeErr(m, Atoms().evaluable, t);
    }
    case kStr: {
      if (depth > kMaxEvalDepth) m.ThrowResource(Atoms().memory);
      Cell f = h[t.value];
      AtomId name = AtomOf(f);
      if (f.aux == 1) {
        if (name == Atoms().dot) {
          // [X] evaluates X
        }
        Num x = EvalDepth(m, m.heap()[t.value + 1], depth + 1);
        return Eval1(m, name, x);
      }
      if (f.aux == 2) {
        if (name == Atoms().dot) {
          Cell tail = Deref(m.heap(), m.heap()[t.value + 2]);
          if (tail.tag == kAtom && AtomOf(tail) == Atoms().nil)
            return EvalDepth(m, m.heap()[t.value + 1], depth + 1);
          TypeErr(m, Atoms().evaluable,
                  m.NewCompound(Atoms().slash, {MakeAtomCell(name), MakeIntCell(2)}));
        }
        Num x = EvalDepth(m, m.heap()[t.value + 1], depth + 1);
        Num y = EvalDepth(m, m.heap()[t.value + 2], depth + 1);
        return Apply2(m, name, x, y);
      }
      NotEvaluable(m, name, f.aux);
    }
    default:
      TypeErr(m, Atoms().evaluable, t);
  }
}

}  // namespace

Num Eval(Machine& m, Cell t) { return EvalDepth(m, t, 0); }

namespace {

// Evaluates a clause-body template in place: kVarSlot cells are read from the
// clause's environment, so `X is (S * 7 + 1) mod M` builds no heap term. Any
// case the template walk does not handle (strings, [X], unusual arities) is
// built on the heap and handed to EvalDepth, so results and errors are those
// of Eval on the built term.
Num EvalTemplateDepth(Machine& m, const Clause& c, Cell t, uint64_t env, int depth) {
  switch (t.tag) {
    case kVarSlot: {
      Cell s = m.heap()[env + 1 + t.value];
      if (s.tag == kUnset) m.ThrowError(MakeAtomCell(Atoms().instantiation_error), m.NewVar());
      return EvalDepth(m, s, depth);
    }
    case kInt:
      return I(IntOf(t));
    case kFloat:
      return Num{false, 0, FloatOf(t)};
    case kAtom:
      return Eval0(m, AtomOf(t));
    case kStr: {
      Cell f = c.cells[t.value];
      AtomId name = AtomOf(f);
      if (depth > kMaxEvalDepth || name == Atoms().dot || f.aux == 0 || f.aux > 2) break;
      if (f.aux == 1)
        return Eval1(m, name, EvalTemplateDepth(m, c, c.cells[t.value + 1], env, depth + 1));
      Num x = EvalTemplateDepth(m, c, c.cells[t.value + 1], env, depth + 1);
      Num y = EvalTemplateDepth(m, c, c.cells[t.value + 2], env, depth + 1);
      return Apply2(m, name, x, y);
    }
    default:
      break;
  }
  return EvalDepth(m, m.BuildTemplate(c, t, env), depth);
}

}  // namespace

Num EvalTemplate(Machine& m, const Clause& c, Cell t, uint64_t env) {
  return EvalTemplateDepth(m, c, t, env, 0);
}

int CompareNum(const Num& a, const Num& b) {
  if (a.is_int && b.is_int) return a.i < b.i ? -1 : a.i > b.i ? 1 : 0;
  double x = a.AsDouble(), y = b.AsDouble();
  return x < y ? -1 : x > y ? 1 : 0;
}

Cell NumCell(const Num& n) { return n.is_int ? MakeIntCell(n.i) : MakeFloatCell(n.f); }

}  // namespace somkb::engine::internal
