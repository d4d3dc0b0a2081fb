// SPDX-License-Identifier: BSD-3-Clause
#include "engine/library/text.h"

#include <cmath>
#include <cstdlib>
#include <limits>

#include "engine/term_copy.h"

namespace somkb::engine::library {

std::u32string DecodeUtf8(std::string_view s) {
  std::u32string out;
  out.reserve(s.size());
  size_t i = 0;
  while (i < s.size()) {
    unsigned char b = static_cast<unsigned char>(s[i]);
    char32_t cp = b;
    size_t extra = 0;
    if (b >= 0xF0 && b < 0xF8) {
      cp = b & 0x07;
      extra = 3;
    } else if (b >= 0xE0) {
      cp = b & 0x0F;
      extra = 2;
    } else if (b >= 0xC0) {
      cp = b & 0x1F;
      extra = 1;
    }
    if (extra > 0 && i + extra < s.size()) {
      bool ok = true;
      for (size_t k = 1; ok && k <= extra; ++k) {
        if ((static_cast<unsigned char>(s[i + k]) & 0xC0) != 0x80) ok = false;
      }
      if (ok) {
        for (size_t k = 1; k <= extra; ++k) {
          cp = (cp << 6) | (static_cast<unsigned char>(s[i + k]) & 0x3F);
        }
        out.push_back(cp);
        i += extra + 1;
        continue;
      }
    }
    out.push_back(b);
    ++i;
  }
  return out;
}

void AppendUtf8(char32_t cp, std::string* out) {
  if (cp < 0x80) {
    out->push_back(static_cast<char>(cp));
  } else if (cp < 0x800) {
    out->push_back(static_cast<char>(0xC0 | (cp >> 6)));
    out->push_back(static_cast<char>(0x80 | (cp & 0x3F)));
  } else if (cp < 0x10000) {
    out->push_back(static_cast<char>(0xE0 | (cp >> 12)));
    out->push_back(static_cast<char>(0x80 | ((cp >> 6) & 0x3F)));
    out->push_back(static_cast<char>(0x80 | (cp & 0x3F)));
  } else {
    out->push_back(static_cast<char>(0xF0 | (cp >> 18)));
    out->push_back(static_cast<char>(0x80 | ((cp >> 12) & 0x3F)));
    out->push_back(static_cast<char>(0x80 | ((cp >> 6) & 0x3F)));
    out->push_back(static_cast<char>(0x80 | (cp & 0x3F)));
  }
}

std::string EncodeUtf8(std::u32string_view codes) {
  std::string out;
  out.reserve(codes.size());
  for (char32_t cp : codes) AppendUtf8(cp, &out);
  return out;
}

size_t Utf8Length(std::string_view s) {
  size_t n = 0;
  for (char ch : s) {
    if ((static_cast<unsigned char>(ch) & 0xC0) != 0x80) ++n;
  }
  return n;
}

ListShape WalkList(TermRef list, std::vector<TermRef>* items) {
  TermRef t = list;
  // Brent's cycle detection: L = [a|L] is not a list (and must not be
  // walked until memory runs out). A list cell is identified by its heap index.
  uint64_t saved = ~uint64_t{0};
  uint64_t power = 1, steps = 0;
  while (t.IsListCell()) {
    const uint64_t at = t.cell().value;
    if (at == saved) return ListShape::kNotList;
    if (++steps == power) {
      saved = at;
      power *= 2;
      steps = 0;
    }
    internal::PollWork();
    if (items != nullptr) items->push_back(t.Arg(0));
    t = t.Arg(1);
  }
  if (t.IsNil()) return ListShape::kProper;
  if (t.IsVar()) return ListShape::kPartial;
  return ListShape::kNotList;
}

std::vector<TermRef> ProperList(CallContext& c, TermRef list) {
  std::vector<TermRef> items;
  switch (WalkList(list, &items)) {
    case ListShape::kProper:
      break;
    case ListShape::kPartial:
      c.ThrowInstantiationError();
    case ListShape::kNotList:
      c.ThrowTypeError("list", list);
  }
  return items;
}

std::string NumberText(CallContext& c, TermRef number) {
  WriteOptions o;
  o.quoted = false;
  return c.ToText(number, o);
}

namespace {

// Text of a code or char list; nullopt when it is neither (or not ground).
std::optional<std::string> ListText(TermRef list, unsigned kinds) {
  std::string out;
  TermRef t = list;
  bool codes = false, chars = false;
  while (t.IsListCell()) {
    TermRef e = t.Arg(0);
    if (e.IsInt() && (kinds & kTextCodes) && !chars && IsCharCode(e.IntValue())) {
      codes = true;
      AppendUtf8(static_cast<char32_t>(e.IntValue()), &out);
    } else if (e.IsAtom() && (kinds & kTextChars) && !codes) {
      std::string_view a = e.AtomText();
      if (Utf8Length(a) != 1) return std::nullopt;
      chars = true;
      out.append(a);
    } else {
      return std::nullopt;
    }
    t = t.Arg(1);
  }
  if (!t.IsNil()) return std::nullopt;
  return out;
}

}  // namespace

std::optional<std::string> TextOf(CallContext& c, TermRef t, unsigned kinds) {
  if (t.IsAtom()) {
    // Every text builtin copies (and often decodes) its input: on a long
    // atom each call is long work without an inference.
    internal::PollWork(t.AtomText().size() / 64);
    if (t.IsNil() && (kinds & (kTextCodes | kTextChars)) && !(kinds & kTextAtom)) {
      return std::string();
    }
    if (kinds & kTextAtom) return std::string(t.AtomText());
    return std::nullopt;
  }
  if (t.IsString()) {
    if (kinds & kTextString) return t.StringValue();
    return std::nullopt;
  }
  if (t.IsNumber()) {
    if (kinds & kTextNumber) return NumberText(c, t);
    return std::nullopt;
  }
  if (t.IsListCell() && (kinds & (kTextCodes | kTextChars))) return ListText(t, kinds);
  return std::nullopt;
}

std::string TextOrThrow(CallContext& c, TermRef t, std::string_view type, unsigned kinds) {
  if (t.IsVar()) c.ThrowInstantiationError();
  std::optional<std::string> s = TextOf(c, t, kinds);
  if (s) return *s;
  if (t.IsListCell() && WalkList(t, nullptr) == ListShape::kPartial) c.ThrowInstantiationError();
  if (t.IsListCell()) {
    // A list with a variable element is not yet text.
    std::vector<TermRef> items;
    WalkList(t, &items);
    for (TermRef e : items) {
      if (e.IsVar()) c.ThrowInstantiationError();
    }
  }
  c.ThrowTypeError(type, t);
}

void AppendCharged(std::string& out, std::string_view part) {
  const size_t before = out.size();
  out.append(part);
  internal::PollWork();
  if ((before >> 16) != (out.size() >> 16)) internal::ChargeBytes(out.size());
}

namespace {
// A list of n codes or chars: the decoded text, the items and 3 cells each.
void ChargeList(size_t n) { internal::ChargeBytes(n * (4 + sizeof(TermRef) + 3 * 16)); }
}  // namespace

TermRef MakeCodes(CallContext& c, std::string_view text) {
  ChargeList(text.size());
  internal::PollWork(text.size() / 64);
  std::u32string cps = DecodeUtf8(text);
  std::vector<TermRef> items;
  items.reserve(cps.size());
  for (char32_t cp : cps) {
    internal::PollWork();
    items.push_back(c.MakeInt(static_cast<int64_t>(cp)));
  }
  return c.MakeList(items);
}

TermRef MakeChars(CallContext& c, std::string_view text) {
  ChargeList(text.size());
  internal::PollWork(text.size() / 64);
  std::u32string cps = DecodeUtf8(text);
  std::vector<TermRef> items;
  items.reserve(cps.size());
  std::string one;
  for (char32_t cp : cps) {
    internal::PollWork();
    one.clear();
    AppendUtf8(cp, &one);
    items.push_back(c.MakeAtom(one));
  }
  return c.MakeList(items);
}

std::string CodesToText(CallContext& c, TermRef list) {
  std::vector<TermRef> items = ProperList(c, list);
  std::string out;
  out.reserve(items.size());
  for (TermRef e : items) {
    internal::PollWork();
    if (e.IsVar()) c.ThrowInstantiationError();
    if (!e.IsInt() || !IsCharCode(e.IntValue())) c.ThrowRepresentationError("character_code");
    AppendUtf8(static_cast<char32_t>(e.IntValue()), &out);
  }
  return out;
}

std::string CharsToText(CallContext& c, TermRef list) {
  std::vector<TermRef> items = ProperList(c, list);
  std::string out;
  out.reserve(items.size());
  for (TermRef e : items) {
    internal::PollWork();
    if (e.IsVar()) c.ThrowInstantiationError();
    if (!e.IsAtom() || Utf8Length(e.AtomText()) != 1) c.ThrowTypeError("character", e);
    out.append(e.AtomText());
  }
  return out;
}

namespace {

int DigitValue(char ch) {
  if (ch >= '0' && ch <= '9') return ch - '0';
  if (ch >= 'a' && ch <= 'z') return ch - 'a' + 10;
  if (ch >= 'A' && ch <= 'Z') return ch - 'A' + 10;
  return 99;
}

bool IsLayout(char ch) {
  return ch == ' ' || ch == '\t' || ch == '\n' || ch == '\r' || ch == '\f' || ch == '\v';
}

// Accumulates digits of `radix` from s[*i]; false if there is none.
bool ReadDigits(std::string_view s, size_t* i, int radix, int64_t* value, bool* overflow) {
  size_t start = *i;
  int64_t v = 0;
  while (*i < s.size() && DigitValue(s[*i]) < radix) {
    int d = DigitValue(s[*i]);
    if (__builtin_mul_overflow(v, radix, &v) || __builtin_add_overflow(v, d, &v)) *overflow = true;
    ++*i;
  }
  *value = v;
  return *i > start;
}

// The code of the character literal after 0' starting at s[*i].
std::optional<int64_t> ReadCharLiteral(std::string_view s, size_t* i) {
  if (*i >= s.size()) return std::nullopt;
  char ch = s[*i];
  if (ch == '\'') {
    // 0''' (quote written twice) is the quote; a lone 0'' is accepted as SWI does.
    ++*i;
    if (*i < s.size() && s[*i] == '\'') ++*i;
    return 39;
  }
  if (ch == '\\') {
    ++*i;
    if (*i >= s.size()) return std::nullopt;
    char e = s[(*i)++];
    switch (e) {
      case 'n':
        return 10;
      case 't':
        return 9;
      case 'r':
        return 13;
      case 'a':
        return 7;
      case 'b':
        return 8;
      case 'f':
        return 12;
      case 'v':
        return 11;
      case 'e':
        return 27;
      case 's':
        return 32;
      case '0':
      case '1':
      case '2':
      case '3':
      case '4':
      case '5':
      case '6':
      case '7': {
        int64_t v = e - '0';
        while (*i < s.size() && s[*i] >= '0' && s[*i] <= '7') v = v * 8 + (s[(*i)++] - '0');
        if (*i < s.size() && s[*i] == '\\') ++*i;
        return v;
      }
      case 'x': {
        int64_t v = 0;
        bool any = false;
        while (*i < s.size() && DigitValue(s[*i]) < 16) {
          v = v * 16 + DigitValue(s[(*i)++]);
          any = true;
        }
        if (!any) return std::nullopt;
        if (*i < s.size() && s[*i] == '\\') ++*i;
        return v;
      }
      case '\\':
      case '\'':
      case '"':
      case '`':
        return static_cast<unsigned char>(e);
      default:
        return std::nullopt;
    }
  }
  std::u32string one = DecodeUtf8(s.substr(*i, 4));
  std::string enc;
  AppendUtf8(one[0], &enc);
  *i += enc.size();
  return static_cast<int64_t>(one[0]);
}

}  // namespace

std::optional<ParsedNumber> ParseNumber(std::string_view s, bool* overflow_out) {
  bool overflow = false;
  size_t i = 0;
  while (i < s.size() && IsLayout(s[i])) ++i;
  bool negative = false;
  if (i < s.size() && (s[i] == '-' || s[i] == '+')) {
    negative = s[i] == '-';
    ++i;
  }
  if (i >= s.size() || s[i] < '0' || s[i] > '9') return std::nullopt;
  ParsedNumber n;
  size_t start = i;
  if (s[i] == '0' && i + 1 < s.size() && s[i + 1] == '\'') {
    i += 2;
    std::optional<int64_t> code = ReadCharLiteral(s, &i);
    if (!code || i != s.size()) return std::nullopt;
    n.i = negative ? -*code : *code;
    return n;
  }
  if (s[i] == '0' && i + 2 < s.size() && (s[i + 1] == 'x' || s[i + 1] == 'o' || s[i + 1] == 'b')) {
    int radix = s[i + 1] == 'x' ? 16 : s[i + 1] == 'o' ? 8 : 2;
    i += 2;
    int64_t v;
    if (!ReadDigits(s, &i, radix, &v, &overflow) || i != s.size()) return std::nullopt;
    if (overflow) {
      if (overflow_out) *overflow_out = true;
      return std::nullopt;
    }
    n.i = negative ? -v : v;
    return n;
  }
  int64_t v;
  ReadDigits(s, &i, 10, &v, &overflow);
  if (i < s.size() && s[i] == '\'' && !overflow && v >= 2 && v <= 36) {
    // Radix notation R'digits.
    size_t j = i + 1;
    int64_t rv;
    if (ReadDigits(s, &j, static_cast<int>(v), &rv, &overflow) && j == s.size()) {
      if (overflow) {
        if (overflow_out) *overflow_out = true;
        return std::nullopt;
      }
      n.i = negative ? -rv : rv;
      return n;
    }
    return std::nullopt;
  }
  bool is_float = false;
  if (i + 1 < s.size() && s[i] == '.' && s[i + 1] >= '0' && s[i + 1] <= '9') {
    is_float = true;
    i += 1;
    while (i < s.size() && s[i] >= '0' && s[i] <= '9') ++i;
  }
  if (i < s.size() && (s[i] == 'e' || s[i] == 'E')) {
    size_t j = i + 1;
    if (j < s.size() && (s[j] == '+' || s[j] == '-')) ++j;
    if (j < s.size() && s[j] >= '0' && s[j] <= '9') {
      while (j < s.size() && s[j] >= '0' && s[j] <= '9') ++j;
      i = j;
      is_float = true;
    }
  }
  if (is_float) {
    std::string digits(s.substr(start, i - start));
    double f = std::strtod(digits.c_str(), nullptr);
    if (s.substr(i) == "Inf") {
      f = std::numeric_limits<double>::infinity();
      i = s.size();
    } else if (s.substr(i) == "NaN") {
      f = std::numeric_limits<double>::quiet_NaN();
      i = s.size();
    }
    if (i != s.size()) return std::nullopt;
    n.is_float = true;
    n.f = negative ? -f : f;
    return n;
  }
  if (i != s.size()) return std::nullopt;
  if (overflow) {
    if (overflow_out) *overflow_out = true;
    return std::nullopt;
  }
  n.i = negative ? -v : v;
  return n;
}

TermRef MakeNumber(CallContext& c, const ParsedNumber& n) {
  return n.is_float ? c.MakeFloat(n.f) : c.MakeInt(n.i);
}

TermRef ParseNumberOrThrow(CallContext& c, std::string_view text) {
  bool overflow = false;
  std::optional<ParsedNumber> n = ParseNumber(text, &overflow);
  if (!n) {
    if (overflow) c.ThrowEvaluationError("int_overflow");
    c.ThrowSyntaxError("illegal_number");
  }
  return MakeNumber(c, *n);
}

}  // namespace somkb::engine::library
