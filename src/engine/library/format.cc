// SPDX-License-Identifier: BSD-3-Clause
//
// format/1,2,3 with SWI-Prolog's directives: ~w ~p ~q ~k ~a ~d ~D ~f ~e ~g
// ~s ~n ~c ~r ~R ~i ~* ~~ and column stops (~N| ~N+ with ~t fill points),
// writing to the query's output or to atom(A), string(S), codes(C[,T]) and
// chars(C[,T]) sinks. The whole text is built first, so a format error
// writes nothing. Columns count from the start of the text this call
// produces (the sink's earlier column is not known).
#include <cmath>
#include <cstdio>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "engine/library/library_internal.h"
#include "engine/library/streams.h"
#include "engine/library/text.h"
#include "engine/term_copy.h"

namespace somkb::engine::library {
namespace {

[[noreturn]] void FormatError(CallContext& c, std::string_view message) {
  TermRef arg = c.MakeAtom(message);
  c.ThrowError(c.MakeCompound("format", std::span<const TermRef>(&arg, 1)));
}

[[noreturn]] void ArgumentTypeError(CallContext& c, char directive, TermRef culprit) {
  std::string d(1, directive);
  TermRef args[2] = {c.MakeAtom(d), culprit};
  c.ThrowError(c.MakeCompound("format_argument_type", args));
}

// Column, repeat count and precision arguments are capped so that a typo such
// as ~99999999999c gives an error instead of exhausting memory.
constexpr int64_t kMaxNumericArgument = 1'000'000;
// PollWork units per 64 KiB of formatted text.
constexpr uint64_t kWorkPerCheck = 1024;

class Formatter {
 public:
  Formatter(CallContext& c, std::vector<TermRef> args) : c_(c), args_(std::move(args)) {}

  std::string Run(std::string_view fmt) {
    std::u32string f = DecodeUtf8(fmt);
    size_t next_check = 0;
    for (size_t i = 0; i < f.size(); ++i) {
      // Each directive is capped, but many of them (~*c in a long format,
      // ~p of huge terms) can still build gigabytes: the text held counts
      // against the query's memory budget, and its building polls the limits.
      if (out_.size() >= next_check) {
        internal::ChargeBytes(out_.size());
        internal::PollWork(kWorkPerCheck);
        next_check = out_.size() + (size_t{1} << 16);
      }
      char32_t ch = f[i];
      if (ch != '~') {
        AppendUtf8(ch, &out_);
        if (ch == '\n') NewLine();
        continue;
      }
      if (++i >= f.size()) FormatError(c_, "truncated format specification");
      std::optional<int64_t> num;
      char32_t fill = ' ';
      if (f[i] == '*') {
        TermRef n = Next();
        if (!n.IsInt() || n.IntValue() < 0)
          FormatError(c_, "no or negative integer for `*' argument");
        if (n.IntValue() > kMaxNumericArgument) FormatError(c_, "numeric argument too large");
        num = n.IntValue();
        ++i;
      } else if (f[i] == '`') {
        if (i + 1 >= f.size()) FormatError(c_, "truncated format specification");
        fill = f[i + 1];
        num = static_cast<int64_t>(fill);
        i += 2;
      } else {
        int64_t v = 0;
        bool any = false;
        while (i < f.size() && f[i] >= '0' && f[i] <= '9') {
          v = v * 10 + (f[i] - '0');
          if (v > kMaxNumericArgument) FormatError(c_, "numeric argument too large");
          any = true;
          ++i;
        }
        if (any) num = v;
      }
      if (i >= f.size()) FormatError(c_, "truncated format specification");
      Directive(f[i], num, fill);
    }
    if (next_ < args_.size()) FormatError(c_, "too many arguments");
    return std::move(out_);
  }

 private:
  TermRef Next() {
    if (next_ >= args_.size()) FormatError(c_, "not enough arguments");
    return args_[next_++];
  }

  void NewLine() {
    line_start_ = out_.size();
    last_stop_ = 0;
    fills_.clear();
  }

  // Current column: code points since the last newline.
  int64_t Column() const {
    return static_cast<int64_t>(Utf8Length(std::string_view(out_).substr(line_start_)));
  }

  void Write(const TermRef& t, bool quoted, bool ignore_ops, bool number_vars) {
    WriteOptions o;
    o.quoted = quoted;
    o.ignore_ops = ignore_ops;
    o.number_vars = number_vars;
    std::string s = c_.ToText(t, o);
    out_ += s;
    size_t nl = s.rfind('\n');
    if (nl != std::string::npos) {
      line_start_ = out_.size() - (s.size() - nl - 1);
      last_stop_ = 0;
      fills_.clear();
    }
  }

  // A column stop at `target`: pads the segment since the previous stop.
  void ColumnStop(int64_t target) {
    int64_t col = Column();
    if (col < target) {
      int64_t pad = target - col;
      if (fills_.empty()) fills_.push_back({out_.size(), ' '});
      // Distribute the padding over the fill points; the remainder goes right.
      const int64_t n = static_cast<int64_t>(fills_.size());
      std::vector<int64_t> share(fills_.size(), pad / n);
      for (int64_t k = 0; k < pad % n; ++k) share[n - 1 - k] += 1;
      for (int64_t k = n - 1; k >= 0; --k) {
        std::string s;
        for (int64_t j = 0; j < share[k]; ++j) AppendUtf8(fills_[k].fill, &s);
        out_.insert(fills_[k].pos, s);
      }
    }
    last_stop_ = target > col ? target : col;
    fills_.clear();
  }

  static std::string GroupDigits(std::string digits, int64_t group, bool thousands) {
    bool negative = !digits.empty() && digits[0] == '-';
    if (negative) digits.erase(0, 1);
    std::string frac;
    if (group > 0) {
      const size_t g = static_cast<size_t>(group);
      std::string padded;
      if (digits.size() <= g) padded.append(g + 1 - digits.size(), '0');
      padded.append(digits);
      frac.assign(padded, padded.size() - g, g);
      digits.assign(padded, 0, padded.size() - g);
    }
    if (thousands) {
      std::string g;
      int k = 0;
      for (size_t i = digits.size(); i-- > 0;) {
        g.insert(g.begin(), digits[i]);
        if (++k % 3 == 0 && i > 0) g.insert(g.begin(), ',');
      }
      digits = g;
    }
    std::string r = negative ? "-" : "";
    r += digits;
    if (group > 0) {
      r += '.';
      r.append(frac);
    }
    return r;
  }

  void Directive(char32_t d, std::optional<int64_t> num, char32_t fill) {
    switch (d) {
      case 'w':
        Write(Next(), false, false, true);
        break;
      case 'p':
      case 'q':
        Write(Next(), true, false, true);
        break;
      case 'k':
        Write(Next(), true, true, false);
        break;
      case 'a': {
        TermRef t = Next();
        if (t.IsVar()) c_.ThrowInstantiationError();
        if (!t.IsAtomic()) ArgumentTypeError(c_, 'a', t);
        out_ += *TextOf(c_, t, kTextAtom | kTextString | kTextNumber);
        break;
      }
      case 'd':
      case 'D': {
        TermRef t = Next();
        if (t.IsVar()) c_.ThrowInstantiationError();
        if (!t.IsInt()) ArgumentTypeError(c_, static_cast<char>(d), t);
        out_ += GroupDigits(std::to_string(t.IntValue()), num.value_or(0), d == 'D');
        break;
      }
      case 'f':
      case 'e':
      case 'g': {
        TermRef t = Next();
        if (t.IsVar()) c_.ThrowInstantiationError();
        if (!t.IsNumber()) ArgumentTypeError(c_, static_cast<char>(d), t);
        double v = t.NumberValue();
        int prec = static_cast<int>(num.value_or(6));
        char spec[8] = {'%', '.', '*', static_cast<char>(d), 0};
        int len = std::snprintf(nullptr, 0, spec, prec, v);
        std::string s(static_cast<size_t>(len), '\0');
        std::snprintf(s.data(), s.size() + 1, spec, prec, v);
        out_ += s;
        break;
      }
      case 's': {
        TermRef t = Next();
        std::optional<std::string> s = TextOf(c_, t, kTextString | kTextCodes | kTextChars);
        if (!s) {
          if (t.IsNil())
            s = std::string();
          else
            ArgumentTypeError(c_, 's', t);
        }
        out_ += *s;
        break;
      }
      case 'n':
        for (int64_t k = 0; k < num.value_or(1); ++k) {
          out_ += '\n';
          NewLine();
        }
        break;
      case 'c': {
        TermRef t = Next();
        if (t.IsVar()) c_.ThrowInstantiationError();
        if (!t.IsInt() || !IsCharCode(t.IntValue())) ArgumentTypeError(c_, 'c', t);
        for (int64_t k = 0; k < num.value_or(1); ++k) {
          AppendUtf8(static_cast<char32_t>(t.IntValue()), &out_);
        }
        break;
      }
      case 'r':
      case 'R': {
        TermRef t = Next();
        if (t.IsVar()) c_.ThrowInstantiationError();
        if (!t.IsInt()) ArgumentTypeError(c_, static_cast<char>(d), t);
        int64_t radix = num.value_or(8);
        if (radix < 2 || radix > 36) {
          c_.ThrowDomainError("radix", c_.MakeInt(radix));
        }
        int64_t v = t.IntValue();
        bool negative = v < 0;
        uint64_t u = negative ? 0 - static_cast<uint64_t>(v) : static_cast<uint64_t>(v);
        std::string digits;
        const char* alphabet = d == 'r' ? "0123456789abcdefghijklmnopqrstuvwxyz"
                                        : "0123456789ABCDEFGHIJKLMNOPQRSTUVWXYZ";
        do {
          digits.insert(digits.begin(), alphabet[u % static_cast<uint64_t>(radix)]);
          u /= static_cast<uint64_t>(radix);
        } while (u != 0);
        if (negative) digits.insert(digits.begin(), '-');
        out_ += digits;
        break;
      }
      case 'i':
        Next();
        break;
      case '~':
        out_ += '~';
        break;
      case 't':
        fills_.push_back({out_.size(), num ? static_cast<char32_t>(*num) : fill});
        break;
      case '|':
        ColumnStop(num ? *num : Column());
        break;
      case '+':
        if (last_stop_ > kMaxNumericArgument) FormatError(c_, "column too large");
        ColumnStop(last_stop_ + num.value_or(8));
        break;
      default: {
        std::string one;
        AppendUtf8(d, &one);
        c_.ThrowExistenceError("format_character", c_.MakeAtom(one));
      }
    }
  }

  struct Fill {
    size_t pos;     // byte offset in out_
    char32_t fill;  // fill character
  };

  CallContext& c_;
  std::vector<TermRef> args_;
  size_t next_ = 0;
  std::string out_;
  size_t line_start_ = 0;  // byte offset where the current line starts
  int64_t last_stop_ = 0;  // column of the previous column stop
  std::vector<Fill> fills_;
};

std::string FormatText(CallContext& c, TermRef fmt, TermRef args) {
  if (fmt.IsVar()) c.ThrowInstantiationError();
  std::optional<std::string> f = TextOf(c, fmt, kTextAny);
  if (!f) {
    if (fmt.IsNil())
      f = std::string();
    else
      c.ThrowTypeError("format", fmt);
  }
  std::vector<TermRef> items;
  if (WalkList(args, &items) != ListShape::kProper) {
    items.clear();
    items.push_back(args);
  }
  Formatter formatter(c, std::move(items));
  return formatter.Run(*f);
}

bool Format1(CallContext& c) {
  c.Write(FormatText(c, c.Arg(0), c.MakeNil()));
  return true;
}

bool Format2(CallContext& c) {
  c.Write(FormatText(c, c.Arg(0), c.Arg(1)));
  return true;
}

bool Format3(CallContext& c) {
  TermRef sink = c.Arg(0);
  if (sink.IsVar()) c.ThrowInstantiationError();
  if (sink.IsCompound() && (sink.Arity() == 1 || sink.Arity() == 2)) {
    std::string_view kind = sink.Name();
    bool known = kind == "atom" || kind == "string" || kind == "codes" || kind == "chars";
    if (known && (sink.Arity() == 1 || kind == "codes" || kind == "chars")) {
      std::string text = FormatText(c, c.Arg(1), c.Arg(2));
      TermRef value;
      if (kind == "atom") {
        value = c.MakeAtom(text);
      } else if (kind == "string") {
        value = c.MakeString(text);
      } else {
        std::u32string cps = DecodeUtf8(text);
        std::vector<TermRef> items;
        items.reserve(cps.size());
        for (char32_t cp : cps) {
          if (kind == "codes") {
            items.push_back(c.MakeInt(static_cast<int64_t>(cp)));
          } else {
            std::string one;
            AppendUtf8(cp, &one);
            items.push_back(c.MakeAtom(one));
          }
        }
        value = sink.Arity() == 2 ? c.MakeList(items, sink.Arg(1)) : c.MakeList(items);
      }
      return c.Unify(sink.Arg(0), value);
    }
  }
  if (sink.IsAtom() || (sink.IsCompound() && sink.Name() == "$stream" && sink.Arity() == 1)) {
    std::string text = FormatText(c, c.Arg(1), c.Arg(2));
    WriteToStream(c, sink, text);
    return true;
  }
  c.ThrowDomainError("output_sink", sink);
}

}  // namespace

void RegisterFormatBuiltins(BuiltinRegistry& r) {
  r.AddDet("format", 1, Format1);
  r.AddDet("format", 2, Format2);
  r.AddDet("format", 3, Format3);
}

}  // namespace somkb::engine::library
