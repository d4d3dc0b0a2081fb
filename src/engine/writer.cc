// SPDX-License-Identifier: BSD-3-Clause
#include "engine/writer.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "engine/atom_table.h"
#include "engine/term_copy.h"

namespace somkb::engine::internal {
namespace {

bool IsSymbolChar(char c) {
  switch (c) {
    case '+':
    case '-':
    case '*':
    case '/':
    case '\\':
    case '^':
    case '<':
    case '>':
    case '=':
    case '~':
    case ':':
    case '.':
    case '?':
    case '@':
    case '#':
    case '&':
    case '$':
      return true;
    default:
      return false;
  }
}
bool IsAlnum(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
         (static_cast<unsigned char>(c) >= 0x80);
}

// Nested Write calls (each a few hundred bytes of stack) before "...": a
// term nested this deep in non-last arguments is written cut off.
constexpr int kMaxWriteRecursion = 10000;

// Thrown by a budgeted Writer: the term may be cyclic (or a DAG with much
// sharing); WriteTerm checks and writes it another way.
struct CycleSuspect {};

class Writer {
 public:
  Writer(std::string& out,
         const Store& s,
         const WriteOptions& o,
         const OpTable& ops,
         const std::unordered_map<uint64_t, std::string>* names)
      : out_(out), s_(s), o_(o), ops_(ops), names_(names) {}

  // `operand`: t is an operand of an operator (bare operator atoms get parentheses).
  void Write(Cell t, int prio, int depth, bool operand);
  // Makes Write throw CycleSuspect once it has entered `nodes` compound terms
  // (a tree in a store of n cells has fewer than n).
  void set_node_budget(int64_t nodes) { budget_ = nodes; }

 private:
  // Emits a token, inserting a space when it would glue to the previous one.
  void Token(std::string_view tok) {
    if (tok.empty()) return;
    if (!out_.empty()) {
      char a = out_.back();
      char b = tok.front();
      if ((IsAlnum(a) && IsAlnum(b)) || (IsSymbolChar(a) && IsSymbolChar(b)) ||
          (a == ',' && !o_.quoted && false)) {
        out_.push_back(' ');
      }
    }
    out_.append(tok);
  }
  void Raw(std::string_view s) { out_.append(s); }
  void AtomTok(AtomId a) {
    std::string tmp;
    AppendAtom(tmp, Name(a), o_.quoted);
    Token(tmp);
  }
  bool WriteVarName(Cell t);
  bool OperandOpensWithParen(Cell t, int prio) const;
  void WriteAtomic(Cell t);
  void WriteList(Cell t, int depth);

  std::string& out_;
  const Store& s_;
  const WriteOptions& o_;
  const OpTable& ops_;
  const std::unordered_map<uint64_t, std::string>* names_;
  int recursion_ = 0;    // Write calls active
  int64_t budget_ = -1;  // compound terms left before CycleSuspect; -1: no budget
  void Spend() {
    if (budget_ >= 0 && budget_-- == 0) throw CycleSuspect{};
    // A term with much sharing is written in full, exponentially long: the
    // text counts against the query's memory budget, and the writing polls its limits.
    PollWork();
    if (out_.size() >= next_charge_) {
      ChargeBytes(out_.size());
      next_charge_ = out_.size() + (size_t{1} << 16);
    }
  }
  size_t next_charge_ = 0;
};

void Writer::WriteAtomic(Cell t) {
  switch (t.tag) {
    case kAtom:
      AtomTok(AtomOf(t));
      return;
    case kInt: {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%lld", static_cast<long long>(IntOf(t)));
      Token(buf);
      return;
    }
    case kFloat: {
      double v = FloatOf(t);
      if (std::isinf(v)) {
        Token(o_.quoted ? (v > 0 ? "1.0Inf" : "-1.0Inf") : (v > 0 ? "inf" : "-inf"));
      } else if (std::isnan(v)) {
        Token(o_.quoted ? "1.5NaN" : "nan");
      } else {
        Token(FormatFloat(v));
      }
      return;
    }
    case kString: {
      std::string text = StringText(s_, t);
      if (!o_.quoted) {
        Token(text);
        return;
      }
      std::string q = "\"";
      for (char c : text) {
        switch (c) {
          case '"':
            q += "\\\"";
            break;
          case '\\':
            q += "\\\\";
            break;
          case '\n':
            q += "\\n";
            break;
          case '\t':
            q += "\\t";
            break;
          default:
            q.push_back(c);
        }
      }
      q.push_back('"');
      Token(q);
      return;
    }
    case kRef: {
      if (names_ != nullptr) {
        auto it = names_->find(t.value);
        if (it != names_->end()) {
          Token(it->second);
          return;
        }
      }
      char buf[32];
      std::snprintf(buf, sizeof buf, "_G%llu", static_cast<unsigned long long>(t.value));
      Token(buf);
      return;
    }
    default:
      Token("<?>");
  }
}

bool Writer::WriteVarName(Cell t) {
  // '$VAR'(N) as A..Z, A1...; '$VAR'('Name') as Name.
  const Cell& f = s_[t.value];
  if (!o_.number_vars || AtomOf(f) != Atoms().dollar_var || f.aux != 1) return false;
  Cell a = Deref(s_, s_[t.value + 1]);
  if (a.tag == kInt && IntOf(a) >= 0) {
    int64_t n = IntOf(a);
    std::string name(1, static_cast<char>('A' + n % 26));
    if (n >= 26) name += std::to_string(n / 26);
    Token(name);
    return true;
  }
  if (a.tag == kAtom) {
    Token(Name(AtomOf(a)));
    return true;
  }
  return false;
}

void Writer::WriteList(Cell t, int depth) {
  Raw("[");
  int count = 0;
  while (true) {
    if (o_.max_depth && count + 1 >= o_.max_depth) {
      if (count > 0) out_.back() = '|';
      Raw("...");
      break;
    }
    Spend();
    Write(s_[t.value + 1], 999, depth + 1, false);
    Cell tail = Deref(s_, s_[t.value + 2]);
    ++count;
    if (tail.tag == kStr && AtomOf(s_[tail.value]) == Atoms().dot && s_[tail.value].aux == 2) {
      Raw(",");
      t = tail;
      continue;
    }
    if (tail.tag == kAtom && AtomOf(tail) == Atoms().nil) break;
    Raw("|");
    Write(tail, 999, depth + 1, false);
    break;
  }
  Raw("]");
}

// Whether compound t, written at priority `prio` and not parenthesized as a
// whole, starts with "(": the leftmost operand down its chain of infix and
// postfix operators is.
bool Writer::OperandOpensWithParen(Cell t, int prio) const {
  if (o_.ignore_ops) return false;
  const WellKnownAtoms& A = Atoms();
  bool top = true;
  for (int steps = 0; steps < 10000; ++steps, top = false) {
    t = Deref(s_, t);
    if (t.tag == kAtom) {
      if (top || prio >= 1200) return false;
      const OpDef d = ops_.Lookup(AtomOf(t));
      return d.any() && std::max({d.prefix, d.infix, d.postfix}) > prio;
    }
    if (t.tag != kStr) return false;
    const Cell& f = s_[t.value];
    const AtomId name = AtomOf(f);
    const uint32_t arity = f.aux;
    if ((name == A.dot && arity == 2) || (name == A.curly && arity == 1 && o_.brace_terms))
      return false;
    if (o_.number_vars && name == A.dollar_var && arity == 1) return false;  // a variable name
    const OpDef d = ops_.Lookup(name);
    if (arity == 2 && d.infix) {
      if (d.infix > prio) return !top;
      prio = d.infix_type == OpType::kYfx ? d.infix : d.infix - 1;
      t = s_[t.value + 1];
      continue;
    }
    if (arity == 1 && d.prefix) return !top && d.prefix > prio;
    if (arity == 1 && d.postfix) {
      if (d.postfix > prio) return !top;
      prio = d.postfix_type == OpType::kYf ? d.postfix : d.postfix - 1;
      t = s_[t.value + 1];
      continue;
    }
    return false;
  }
  return false;
}

void Writer::Write(Cell t, int prio, int depth, bool operand) {
  // Nested (not tail-written) arguments recurse: bound the C++ stack.
  if (recursion_ >= kMaxWriteRecursion) {
    if (budget_ >= 0) throw CycleSuspect{};
    Token("...");
    return;
  }
  ++recursion_;
  struct Leave {
    int& r;
    ~Leave() { --r; }
  } leave{recursion_};
  std::string closers;  // pending ")" of tail-written right operands
  while (true) {
    t = Deref(s_, t);
    if (o_.max_depth && depth >= o_.max_depth) {
      Token("...");
      break;
    }
    if (depth > 200000) {  // bounded C++ stack for pathological left-nested terms
      if (budget_ >= 0) throw CycleSuspect{};
      Token("...");
      break;
    }
    if (t.tag != kStr) {
      if (t.tag == kAtom && AtomOf(t) == Atoms().comma && !operand) {
        Token("','");
        break;
      }
      if (t.tag == kAtom && prio < 1200 && operand) {
        OpDef d = ops_.Lookup(AtomOf(t));
        if (d.any() && std::max({d.prefix, d.infix, d.postfix}) > prio && !o_.ignore_ops) {
          Raw("(");
          WriteAtomic(t);
          Raw(")");
          break;
        }
      }
      WriteAtomic(t);
      break;
    }
    Spend();
    const Cell& f = s_[t.value];
    AtomId name = AtomOf(f);
    uint32_t arity = f.aux;
    const WellKnownAtoms& A = Atoms();
    if (name == A.dot && arity == 2) {
      WriteList(t, depth);
      break;
    }
    if (WriteVarName(t)) break;
    if (!o_.ignore_ops) {
      if (name == A.curly && arity == 1 && o_.brace_terms) {
        Token("{");
        Write(s_[t.value + 1], 1200, depth + 1, false);
        Raw("}");
        break;
      }
      OpDef d = ops_.Lookup(name);
      if (arity == 2 && d.infix) {
        int p = d.infix;
        int lp = d.infix_type == OpType::kYfx ? p : p - 1;
        int rp = d.infix_type == OpType::kXfy ? p : p - 1;
        bool paren = p > prio;
        if (paren) Token("(");
        Write(s_[t.value + 1], lp, depth + 1, true);
        if (name == A.comma) {
          Raw(",");
        } else {
          std::string tmp;
          AppendAtom(tmp, Name(name), o_.quoted);
          bool alpha = !tmp.empty() && IsAlnum(tmp[0]);
          if (alpha || name == A.arrow || name == Intern(":-") || name == A.soft_arrow) {
            if (alpha) {
              Raw(" ");
              Raw(tmp);
              Raw(" ");
            } else {
              Token(tmp);
            }
          } else {
            Token(tmp);
          }
        }
        if (paren) closers.insert(closers.begin(), ')');
        t = s_[t.value + 2];
        prio = rp;
        operand = true;
        ++depth;
        continue;
      }
      if (arity == 1 && d.prefix && name != A.minus && name != A.plus) {
        // fallthrough to generic prefix handling below
      }
      if (arity == 1 && d.prefix) {
        int p = d.prefix;
        int ap = d.prefix_type == OpType::kFy ? p : p - 1;
        Cell arg = Deref(s_, s_[t.value + 1]);
        bool paren = p > prio;
        if (paren) Token("(");
        AtomTok(name);
        // - 1 and - (1) differ from -1: separate a prefix minus/plus from a number.
        if ((arg.tag == kInt || arg.tag == kFloat) && (name == A.minus || name == A.plus)) Raw(" ");
        if (arg.tag == kAtom && ops_.Lookup(AtomOf(arg)).any()) Raw(" ");
        if (arg.tag == kStr) {
          OpDef ad = ops_.Lookup(AtomOf(s_[arg.value]));
          uint32_t aa = s_[arg.value].aux;
          const int op_prio = aa == 2 ? ad.infix : aa == 1 ? ad.prefix : 0;
          // The operand will be parenthesized. "-(a+b)" stays glued as SWI
          // writes it, but glued "\+(a,b)" would read back as \+/2 (and
          // "-(a:-b)" not at all): an operand above 999 needs the space.
          if (op_prio > ap && op_prio > 999) Raw(" ");
          // Not parenthesized itself, but its text opens with a parenthesized
          // left operand: glued, "\+(a;b)+c" reads back as +(\+(a;b), c).
          if (op_prio <= ap && OperandOpensWithParen(arg, ap)) Raw(" ");
        }
        if (paren) closers.insert(closers.begin(), ')');
        t = s_[t.value + 1];
        prio = ap;
        operand = true;
        ++depth;
        continue;
      }
      if (arity == 1 && d.postfix) {
        int p = d.postfix;
        int ap = d.postfix_type == OpType::kYf ? p : p - 1;
        bool paren = p > prio;
        if (paren) Token("(");
        Write(s_[t.value + 1], ap, depth + 1, true);
        AtomTok(name);
        if (paren) Raw(")");
        break;
      }
    }
    // Canonical form name(arg, ...).
    AtomTok(name);
    Raw("(");
    for (uint32_t i = 0; i + 1 < arity; ++i) {
      Write(s_[t.value + 1 + i], 999, depth + 1, false);
      Raw(",");
    }
    closers.insert(closers.begin(), ')');
    t = s_[t.value + arity];
    prio = 999;
    operand = false;
    ++depth;
  }
  Raw(closers);
}

}  // namespace

bool AtomNeedsQuotes(std::string_view s) {
  if (s.empty()) return true;
  if (s == "[]" || s == "!" || s == ";" || s == "{}") return false;
  if (s == ",") return true;
  if (s == "|") return true;
  unsigned char c0 = static_cast<unsigned char>(s[0]);
  if (c0 >= 'a' && c0 <= 'z') {
    for (char c : s) {
      if (!IsAlnum(c)) return true;
    }
    return false;
  }
  bool all_symbol = true;
  for (char c : s) {
    if (!IsSymbolChar(c)) {
      all_symbol = false;
      break;
    }
  }
  return !all_symbol;
}

void AppendAtom(std::string& out, std::string_view name, bool quoted) {
  if (!quoted || !AtomNeedsQuotes(name)) {
    out.append(name);
    return;
  }
  out.push_back('\'');
  for (char c : name) {
    switch (c) {
      case '\'':
        out += "\\'";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\t':
        out += "\\t";
        break;
      case '\r':
        out += "\\r";
        break;
      case '\a':
        out += "\\a";
        break;
      case '\b':
        out += "\\b";
        break;
      case '\f':
        out += "\\f";
        break;
      case '\v':
        out += "\\v";
        break;
      case '\0':
        out += "\\0\\";
        break;
      default:
        out.push_back(c);
    }
  }
  out.push_back('\'');
}

std::string FormatFloat(double v) {
  char buf[64];
  for (int prec = 15; prec <= 17; ++prec) {
    std::snprintf(buf, sizeof buf, "%.*g", prec, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  std::string s = buf;
  size_t e = s.find('e');
  if (s.find('.') == std::string::npos) {
    if (e == std::string::npos) {
      s += ".0";
    } else {
      s.insert(e, ".0");
    }
  }
  // SWI writes 1.0e22 and 1.0e-7 (no "+" and no leading zeros in the exponent).
  e = s.find('e');
  if (e != std::string::npos) {
    std::string mant = s.substr(0, e);
    std::string ex = s.substr(e + 1);
    bool neg = !ex.empty() && ex[0] == '-';
    if (!ex.empty() && (ex[0] == '+' || ex[0] == '-')) ex = ex.substr(1);
    while (ex.size() > 2 && ex[0] == '0') ex = ex.substr(1);
    s = mant + "e" + (neg ? "-" : "") + ex;
  }
  return s;
}

namespace {

// Writes a cyclic term t as SWI-Prolog does: @(Template, [S_1=Value, ...]),
// where each S_i stands for a compound term that contains itself.
void WriteCyclic(std::string& out,
                 const Store& s,
                 Cell t,
                 const WriteOptions& options,
                 const OpTable& ops,
                 int priority) {
  Store scratch;
  std::vector<std::pair<Cell, Cell>> bindings;  // (S_i, Value), cells of `scratch`
  Cell tmpl = FactorCycles(s, t, scratch, &bindings);
  std::unordered_map<uint64_t, std::string> names;
  std::vector<Cell> items;
  for (size_t i = 0; i < bindings.size(); ++i) {
    names.emplace(bindings[i].first.value, "S_" + std::to_string(i + 1));
    uint64_t eq = scratch.size();
    scratch.push_back(MakeFunctorCell(Atoms().equals, 2));
    scratch.push_back(bindings[i].first);
    scratch.push_back(bindings[i].second);
    items.push_back(MakeStrCell(eq));
  }
  Cell list = MakeAtomCell(Atoms().nil);
  for (size_t i = items.size(); i-- > 0;) {
    uint64_t cell = scratch.size();
    scratch.push_back(MakeFunctorCell(Atoms().dot, 2));
    scratch.push_back(items[i]);
    scratch.push_back(list);
    list = MakeStrCell(cell);
  }
  uint64_t root = scratch.size();
  scratch.push_back(MakeFunctorCell(Intern("@"), 2));
  scratch.push_back(tmpl);
  scratch.push_back(list);
  Writer w(out, scratch, options, ops, &names);
  w.Write(MakeStrCell(root), priority, 0, priority < 1200);
}

void WriteAny(std::string& out,
              const Store& s,
              Cell t,
              const WriteOptions& options,
              const OpTable& ops,
              int priority,
              const std::unordered_map<uint64_t, std::string>* var_names) {
  const size_t mark = out.size();
  try {
    Writer w(out, s, options, ops, var_names);
    w.set_node_budget(static_cast<int64_t>(s.size()) + 16);
    w.Write(t, priority, 0, priority < 1200);
    return;
  } catch (const CycleSuspect&) {
    out.resize(mark);
  }
  if (!IsAcyclic(s, t)) {
    WriteCyclic(out, s, t, options, ops, priority);
    return;
  }
  // A deep term, or one with much sharing: written in full (depth-capped).
  Writer w(out, s, options, ops, var_names);
  w.Write(t, priority, 0, priority < 1200);
}

}  // namespace

void WriteTerm(
    std::string& out, const Store& s, Cell t, const WriteOptions& options, const OpTable& ops) {
  WriteAny(out, s, t, options, ops, 1200, nullptr);
}

void WriteTerm(std::string& out,
               const Store& s,
               Cell t,
               const WriteOptions& options,
               const OpTable& ops,
               int priority,
               const std::unordered_map<uint64_t, std::string>* var_names) {
  WriteAny(out, s, t, options, ops, priority, var_names);
}

const OpTable& DefaultOps() {
  static const OpTable* ops = new OpTable();
  return *ops;
}

}  // namespace somkb::engine::internal
