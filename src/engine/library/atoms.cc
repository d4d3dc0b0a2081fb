// SPDX-License-Identifier: BSD-3-Clause
//
// Atom and string builtins: conversion between atoms, strings, numbers and
// code/char lists, concatenation and sub-text enumeration, case, splitting,
// term <-> text. Errors follow ISO where ISO defines the builtin (type_error
// for compound arguments, instantiation_error for missing ones); numbers are
// accepted as text where SWI-Prolog accepts them.
#include <algorithm>
#include <cctype>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "engine/library/library_internal.h"
#include "engine/library/text.h"
#include "engine/term_copy.h"

namespace somkb::engine::library {
namespace {

// ---------------------------------------------------------------------------
// Conversions between atoms/numbers and code or char lists.

// atom_codes/2, atom_chars/2, and the string versions: `chars` selects chars,
// `make_string` makes the first argument a string instead of an atom.
bool TextToList(CallContext& c, bool chars, bool make_string) {
  TermRef a = c.Arg(0);
  TermRef l = c.Arg(1);
  if (!a.IsVar()) {
    if (a.IsCompound()) c.ThrowTypeError(make_string ? "string" : "atom", a);
    std::string text = TextOrThrow(c, a, make_string ? "string" : "atom");
    return c.Unify(l, chars ? MakeChars(c, text) : MakeCodes(c, text));
  }
  std::string text;
  if (l.IsString() || (make_string && l.IsAtom() && !l.IsNil())) {
    // SWI accepts a string (and for string_codes/2 any text) as the list.
    text = *TextOf(c, l, kTextAtom | kTextString);
    return c.Unify(a, make_string ? c.MakeString(text) : c.MakeAtom(text));
  }
  text = chars ? CharsToText(c, l) : CodesToText(c, l);
  return c.Unify(a, make_string ? c.MakeString(text) : c.MakeAtom(text));
}

bool AtomCodes(CallContext& c) { return TextToList(c, false, false); }
bool AtomChars(CallContext& c) { return TextToList(c, true, false); }
bool StringCodes(CallContext& c) { return TextToList(c, false, true); }
bool StringChars(CallContext& c) { return TextToList(c, true, true); }

bool CharCode(CallContext& c) {
  TermRef ch = c.Arg(0);
  TermRef code = c.Arg(1);
  if (!ch.IsVar()) {
    if (!ch.IsAtom() || Utf8Length(ch.AtomText()) != 1) c.ThrowTypeError("character", ch);
    if (!code.IsVar() && !code.IsInt()) c.ThrowTypeError("integer", code);
    std::u32string cp = DecodeUtf8(ch.AtomText());
    return c.Unify(code, c.MakeInt(static_cast<int64_t>(cp[0])));
  }
  if (code.IsVar()) c.ThrowInstantiationError();
  if (!code.IsInt()) c.ThrowTypeError("integer", code);
  if (!IsCharCode(code.IntValue())) c.ThrowRepresentationError("character_code");
  std::string one;
  AppendUtf8(static_cast<char32_t>(code.IntValue()), &one);
  return c.Unify(ch, c.MakeAtom(one));
}

// number_codes/2, number_chars/2, number_string/2 (by `mode`).
enum class NumberMode { kCodes, kChars, kString };

bool NumberToText(CallContext& c, NumberMode mode) {
  TermRef n = c.Arg(0);
  TermRef t = c.Arg(1);
  std::optional<std::string> text;
  if (mode == NumberMode::kString || t.IsString()) {
    if (!t.IsVar()) text = TextOf(c, t, kTextAny);
    if (!t.IsVar() && !text) c.ThrowTypeError("string", t);
  } else if (WalkList(t, nullptr) == ListShape::kProper) {
    // A ground list is parsed even when the number is given (ISO 8.16.7).
    bool ground = true;
    std::vector<TermRef> items;
    WalkList(t, &items);
    for (TermRef e : items) ground = ground && !e.IsVar();
    if (ground) {
      text = mode == NumberMode::kChars ? CharsToText(c, t) : CodesToText(c, t);
    } else if (n.IsVar()) {
      c.ThrowInstantiationError();
    }
  } else if (!t.IsVar() && WalkList(t, nullptr) == ListShape::kNotList) {
    c.ThrowTypeError("list", t);
  }
  if (text) {
    if (mode == NumberMode::kString) {
      // As SWI, number_string/2 fails on text that is not a number.
      std::optional<ParsedNumber> p = ParseNumber(*text);
      return p && c.Unify(n, MakeNumber(c, *p));
    }
    return c.Unify(n, ParseNumberOrThrow(c, *text));
  }
  if (n.IsVar()) c.ThrowInstantiationError();
  if (!n.IsNumber()) c.ThrowTypeError("number", n);
  std::string s = NumberText(c, n);
  switch (mode) {
    case NumberMode::kCodes:
      return c.Unify(t, MakeCodes(c, s));
    case NumberMode::kChars:
      return c.Unify(t, MakeChars(c, s));
    case NumberMode::kString:
      return c.Unify(t, c.MakeString(s));
  }
  return false;
}

bool NumberCodes(CallContext& c) { return NumberToText(c, NumberMode::kCodes); }
bool NumberChars(CallContext& c) { return NumberToText(c, NumberMode::kChars); }
bool NumberString(CallContext& c) { return NumberToText(c, NumberMode::kString); }

// atom_number(?Atom, ?Number): fails (no error) if Atom is not a number.
bool AtomNumber(CallContext& c) {
  TermRef a = c.Arg(0);
  TermRef n = c.Arg(1);
  if (!a.IsVar()) {
    std::optional<std::string> text = TextOf(c, a, kTextAtom | kTextString);
    if (!text) c.ThrowTypeError("atom", a);
    std::optional<ParsedNumber> p = ParseNumber(*text);
    if (!p) return false;
    return c.Unify(n, MakeNumber(c, *p));
  }
  if (n.IsVar()) c.ThrowInstantiationError();
  if (!n.IsNumber()) c.ThrowTypeError("number", n);
  return c.Unify(a, c.MakeAtom(NumberText(c, n)));
}

// atom_string(?Atom, ?String)
bool AtomString(CallContext& c) {
  TermRef a = c.Arg(0);
  TermRef s = c.Arg(1);
  if (!a.IsVar()) {
    std::string text = TextOrThrow(c, a, "atomic", kTextAtom | kTextString | kTextNumber);
    return c.Unify(s, c.MakeString(text));
  }
  if (s.IsVar()) c.ThrowInstantiationError();
  return c.Unify(a, c.MakeAtom(TextOrThrow(c, s, "string")));
}

// string_to_atom(?String, ?Atom)
bool StringToAtom(CallContext& c) {
  TermRef s = c.Arg(0);
  TermRef a = c.Arg(1);
  if (!s.IsVar()) return c.Unify(a, c.MakeAtom(TextOrThrow(c, s, "string")));
  if (a.IsVar()) c.ThrowInstantiationError();
  return c.Unify(s,
                 c.MakeString(TextOrThrow(c, a, "atomic", kTextAtom | kTextString | kTextNumber)));
}

// string(S) conversion of any text: text_to_string/2, string/1 is the core's.
bool TextToString(CallContext& c) {
  TermRef t = c.Arg(0);
  if (t.IsVar()) {
    TermRef s = c.Arg(1);
    if (s.IsVar()) c.ThrowInstantiationError();
    return c.Unify(t, c.MakeString(TextOrThrow(c, s, "string")));
  }
  return c.UnifyArg(1, c.MakeString(TextOrThrow(c, t, "text")));
}

// number of characters: atom_length/2 (ISO, numbers accepted as SWI does),
// string_length/2.
bool TextLength(CallContext& c, std::string_view type) {
  TermRef a = c.Arg(0);
  TermRef l = c.Arg(1);
  if (a.IsVar()) c.ThrowInstantiationError();
  if (!l.IsVar()) {
    if (!l.IsInt()) c.ThrowTypeError("integer", l);
    if (l.IntValue() < 0) c.ThrowDomainError("not_less_than_zero", l);
  }
  if (a.IsCompound()) c.ThrowTypeError(type, a);
  std::string text = TextOrThrow(c, a, type);
  return c.Unify(l, c.MakeInt(static_cast<int64_t>(Utf8Length(text))));
}

bool AtomLength(CallContext& c) { return TextLength(c, "atom"); }
bool StringLength(CallContext& c) { return TextLength(c, "string"); }

// ---------------------------------------------------------------------------
// Concatenation: atom_concat/3, string_concat/3 (nondeterministic when the
// first two arguments are unbound).

struct ConcatState {
  std::u32string whole;
  size_t next = 0;  // next split point, in code points
};

Outcome Concat(CallContext& c, bool make_string) {
  TermRef a = c.Arg(0);
  TermRef b = c.Arg(1);
  TermRef whole = c.Arg(2);
  std::string_view type = make_string ? "string" : "atomic";
  auto make = [&](std::string_view s) { return make_string ? c.MakeString(s) : c.MakeAtom(s); };
  if (c.first_call()) {
    if (a.IsCompound()) c.ThrowTypeError(make_string ? "string" : "atom", a);
    if (b.IsCompound()) c.ThrowTypeError(make_string ? "string" : "atom", b);
    if (!a.IsVar() && !b.IsVar()) {
      std::string sa = TextOrThrow(c, a, type);
      std::string sb = TextOrThrow(c, b, type);
      return c.Unify(whole, make(sa + sb)) ? Outcome::kTrue : Outcome::kFail;
    }
    if (whole.IsVar()) c.ThrowInstantiationError();
    if (whole.IsCompound()) c.ThrowTypeError(make_string ? "string" : "atom", whole);
    std::string sw = TextOrThrow(c, whole, type);
    if (!a.IsVar()) {
      std::string sa = TextOrThrow(c, a, type);
      if (sw.compare(0, sa.size(), sa) != 0) return Outcome::kFail;
      return c.Unify(b, make(std::string_view(sw).substr(sa.size()))) ? Outcome::kTrue
                                                                      : Outcome::kFail;
    }
    if (!b.IsVar()) {
      std::string sb = TextOrThrow(c, b, type);
      if (sb.size() > sw.size() || sw.compare(sw.size() - sb.size(), sb.size(), sb) != 0) {
        return Outcome::kFail;
      }
      return c.Unify(a, make(std::string_view(sw).substr(0, sw.size() - sb.size())))
                 ? Outcome::kTrue
                 : Outcome::kFail;
    }
    ConcatState st;
    st.whole = DecodeUtf8(sw);
    c.redo_state() = std::move(st);
  }
  auto* st = std::any_cast<ConcatState>(&c.redo_state());
  while (st->next <= st->whole.size()) {
    size_t k = st->next++;
    std::u32string_view w(st->whole);
    bool ok =
        c.Unify(a, make(EncodeUtf8(w.substr(0, k)))) && c.Unify(b, make(EncodeUtf8(w.substr(k))));
    if (ok) return st->next > st->whole.size() ? Outcome::kTrue : Outcome::kRetry;
  }
  return Outcome::kFail;
}

Outcome AtomConcat(CallContext& c) { return Concat(c, false); }
Outcome StringConcat(CallContext& c) { return Concat(c, true); }

// ---------------------------------------------------------------------------
// sub_atom/5 and sub_string/5.

struct SubState {
  std::u32string text;
  std::u32string sub;    // bound Sub, when searching
  bool search = false;   // enumerate occurrences of sub
  int64_t b = 0, l = 0;  // next candidate (Before, Length)
  int64_t fixed_b = -1, fixed_l = -1, fixed_a = -1;
};

// An optional integer argument. Not std::optional: its empty payload is
// uninitialised, and the optimiser's branch-free tests of `b && *b < 0` read
// it, which memory checkers report on every call.
struct OptIndex {
  bool has = false;
  int64_t v = 0;
  explicit operator bool() const { return has; }
  int64_t operator*() const { return v; }
  int64_t value_or(int64_t d) const { return has ? v : d; }
};

OptIndex OptionalIndex(CallContext& c, TermRef t) {
  if (t.IsVar()) return {};
  if (!t.IsInt()) c.ThrowTypeError("integer", t);
  return {true, t.IntValue()};
}

Outcome SubText(CallContext& c, bool make_string) {
  TermRef whole = c.Arg(0);
  auto make = [&](std::string_view s) { return make_string ? c.MakeString(s) : c.MakeAtom(s); };
  if (c.first_call()) {
    if (whole.IsVar()) c.ThrowInstantiationError();
    if (whole.IsCompound()) c.ThrowTypeError(make_string ? "string" : "atom", whole);
    std::string text = TextOrThrow(c, whole, make_string ? "string" : "atom");
    SubState st;
    const OptIndex b = OptionalIndex(c, c.Arg(1));
    const OptIndex l = OptionalIndex(c, c.Arg(2));
    const OptIndex a = OptionalIndex(c, c.Arg(3));
    TermRef sub = c.Arg(4);
    if (!sub.IsVar()) {
      if (!make_string && !sub.IsAtom()) c.ThrowTypeError("atom", sub);
      if (make_string && sub.IsCompound()) c.ThrowTypeError("string", sub);
    }
    st.text = DecodeUtf8(text);
    const int64_t n = static_cast<int64_t>(st.text.size());
    if (b.value_or(0) < 0 || l.value_or(0) < 0 || a.value_or(0) < 0) return Outcome::kFail;
    // Every one of B, L, A is at most the length (this also keeps sums below in range).
    if (b.value_or(0) > n || l.value_or(0) > n || a.value_or(0) > n) return Outcome::kFail;
    if (!sub.IsVar()) {
      std::u32string s = DecodeUtf8(TextOrThrow(c, sub, make_string ? "string" : "atom"));
      const int64_t sl = static_cast<int64_t>(s.size());
      if (l.value_or(sl) != sl) return Outcome::kFail;
      if (b || a) {
        int64_t start = b ? *b : n - sl - *a;
        if (start < 0 || start + sl > n || (a && n - start - sl != *a)) return Outcome::kFail;
        if (st.text.compare(static_cast<size_t>(start), s.size(), s) != 0) return Outcome::kFail;
        return c.UnifyArg(1, c.MakeInt(start)) && c.UnifyArg(2, c.MakeInt(sl)) &&
                       c.UnifyArg(3, c.MakeInt(n - start - sl))
                   ? Outcome::kTrue
                   : Outcome::kFail;
      }
      st.search = true;
      st.sub = std::move(s);
      st.b = 0;
    } else {
      // Determine B and L where two of B, L, A fix the third.
      if (b && l) {
        if (*b + *l > n) return Outcome::kFail;
        std::u32string_view t(st.text);
        return c.UnifyArg(3, c.MakeInt(n - *b - *l)) &&
                       c.UnifyArg(4, make(EncodeUtf8(t.substr(*b, *l))))
                   ? Outcome::kTrue
                   : Outcome::kFail;
      }
      if (b && a) {
        int64_t len = n - *b - *a;
        if (len < 0) return Outcome::kFail;
        std::u32string_view t(st.text);
        return c.UnifyArg(2, c.MakeInt(len)) && c.UnifyArg(4, make(EncodeUtf8(t.substr(*b, len))))
                   ? Outcome::kTrue
                   : Outcome::kFail;
      }
      if (l && a) {
        int64_t start = n - *l - *a;
        if (start < 0) return Outcome::kFail;
        std::u32string_view t(st.text);
        return c.UnifyArg(1, c.MakeInt(start)) &&
                       c.UnifyArg(4, make(EncodeUtf8(t.substr(start, *l))))
                   ? Outcome::kTrue
                   : Outcome::kFail;
      }
      if (b) st.fixed_b = *b;
      if (l) st.fixed_l = *l;
      if (a) st.fixed_a = *a;
      st.b = b ? *b : 0;
    }
    c.redo_state() = std::move(st);
  }
  auto* st = std::any_cast<SubState>(&c.redo_state());
  const int64_t n = static_cast<int64_t>(st->text.size());
  std::u32string_view t(st->text);
  if (st->search) {
    const int64_t sl = static_cast<int64_t>(st->sub.size());
    while (st->b + sl <= n) {
      size_t pos = st->text.find(st->sub, static_cast<size_t>(st->b));
      if (pos == std::u32string::npos) return Outcome::kFail;
      int64_t start = static_cast<int64_t>(pos);
      internal::PollWork(1 + (pos - static_cast<size_t>(st->b)) / 64);
      st->b = start + 1;
      bool ok = c.UnifyArg(1, c.MakeInt(start)) && c.UnifyArg(2, c.MakeInt(sl)) &&
                c.UnifyArg(3, c.MakeInt(n - start - sl));
      if (ok) return Outcome::kRetry;
    }
    return Outcome::kFail;
  }
  // General enumeration in the order of ISO: B ascending, then L ascending.
  // At most one of B, L, A is fixed here (two fix the answer, handled above).
  while (st->b <= n) {
    int64_t b = st->b;
    int64_t len;
    if (st->fixed_l >= 0) {
      len = st->fixed_l;
      ++st->b;
    } else if (st->fixed_a >= 0) {
      len = n - b - st->fixed_a;
      ++st->b;
    } else {
      len = st->l;
      if (len >= n - b) {
        st->b = st->fixed_b >= 0 ? n + 1 : b + 1;
        st->l = 0;
      } else {
        ++st->l;
      }
    }
    // Each answer makes an atom of its sub-text (charged when new): polled.
    internal::PollWork(1 + static_cast<uint64_t>(std::max<int64_t>(len, 0)) / 64);
    if (len < 0 || b + len > n) continue;
    bool ok = c.UnifyArg(1, c.MakeInt(b)) && c.UnifyArg(2, c.MakeInt(len)) &&
              c.UnifyArg(3, c.MakeInt(n - b - len)) &&
              c.UnifyArg(4, make(EncodeUtf8(t.substr(b, len))));
    if (ok) return st->b > n ? Outcome::kTrue : Outcome::kRetry;
  }
  return Outcome::kFail;
}

Outcome SubAtom(CallContext& c) { return SubText(c, false); }
Outcome SubString(CallContext& c) { return SubText(c, true); }

// ---------------------------------------------------------------------------
// Case conversion (ASCII and Latin-1 letters).

char32_t ToUpper(char32_t cp) {
  if (cp >= 'a' && cp <= 'z') return cp - 32;
  if (cp >= 0xE0 && cp <= 0xFE && cp != 0xF7) return cp - 32;
  if (cp >= 0x3B1 && cp <= 0x3C9 && cp != 0x3C2) return cp - 32;  // Greek
  if (cp >= 0x430 && cp <= 0x44F) return cp - 32;                 // Cyrillic
  return cp;
}

char32_t ToLower(char32_t cp) {
  if (cp >= 'A' && cp <= 'Z') return cp + 32;
  if (cp >= 0xC0 && cp <= 0xDE && cp != 0xD7) return cp + 32;
  if (cp >= 0x391 && cp <= 0x3A9 && cp != 0x3A2) return cp + 32;
  if (cp >= 0x410 && cp <= 0x42F) return cp + 32;
  return cp;
}

std::string MapCase(std::string_view text, bool upper) {
  std::u32string cps = DecodeUtf8(text);
  for (char32_t& cp : cps) cp = upper ? ToUpper(cp) : ToLower(cp);
  return EncodeUtf8(cps);
}

bool CaseConvert(CallContext& c, bool upper, bool make_string) {
  TermRef a = c.Arg(0);
  if (a.IsVar()) c.ThrowInstantiationError();
  std::string text = MapCase(TextOrThrow(c, a, make_string ? "string" : "atom"), upper);
  return c.UnifyArg(1, make_string ? c.MakeString(text) : c.MakeAtom(text));
}

bool UpcaseAtom(CallContext& c) { return CaseConvert(c, true, false); }
bool DowncaseAtom(CallContext& c) { return CaseConvert(c, false, false); }
bool StringUpper(CallContext& c) { return CaseConvert(c, true, true); }
bool StringLower(CallContext& c) { return CaseConvert(c, false, true); }

// ---------------------------------------------------------------------------
// string_code/3, split_string/4, atomic_list_concat/2,3, text_concat/3.

bool StringCode(CallContext& c) {
  TermRef i = c.Arg(0);
  if (i.IsVar()) c.ThrowInstantiationError();
  if (!i.IsInt()) c.ThrowTypeError("integer", i);
  if (i.IntValue() < 0) c.ThrowDomainError("not_less_than_zero", i);
  std::u32string cps = DecodeUtf8(TextOrThrow(c, c.Arg(1), "string"));
  int64_t k = i.IntValue();
  if (k < 1 || k > static_cast<int64_t>(cps.size())) return false;
  return c.UnifyArg(2, c.MakeInt(static_cast<int64_t>(cps[k - 1])));
}

bool SplitString(CallContext& c) {
  std::u32string s = DecodeUtf8(TextOrThrow(c, c.Arg(0), "string"));
  std::u32string sep = DecodeUtf8(TextOrThrow(c, c.Arg(1), "string"));
  std::u32string pad = DecodeUtf8(TextOrThrow(c, c.Arg(2), "string"));
  auto is_in = [](const std::u32string& set, char32_t cp) {
    return set.find(cp) != std::u32string::npos;
  };
  std::vector<std::u32string> fields;
  if (sep.empty()) {
    fields.push_back(s);
  } else {
    size_t start = 0;
    for (size_t i = 0; i <= s.size(); ++i) {
      if (i == s.size() || is_in(sep, s[i])) {
        fields.push_back(s.substr(start, i - start));
        start = i + 1;
      }
    }
  }
  std::vector<TermRef> items;
  items.reserve(fields.size());
  for (std::u32string& f : fields) {
    size_t b = 0, e = f.size();
    while (b < e && is_in(pad, f[b])) ++b;
    while (e > b && is_in(pad, f[e - 1])) --e;
    items.push_back(c.MakeString(EncodeUtf8(std::u32string_view(f).substr(b, e - b))));
  }
  return c.UnifyArg(3, c.MakeList(items));
}

// Text of an atomic element of atomic_list_concat's list.
std::string AtomicText(CallContext& c, TermRef e) {
  if (e.IsVar()) c.ThrowInstantiationError();
  if (!e.IsAtomic()) c.ThrowTypeError("atomic", e);
  return *TextOf(c, e, kTextAtom | kTextString | kTextNumber);
}

bool AtomicListConcat2(CallContext& c) {
  std::vector<TermRef> items = ProperList(c, c.Arg(0));
  std::string out;
  for (TermRef e : items) AppendCharged(out, AtomicText(c, e));
  return c.UnifyArg(1, c.MakeAtom(out));
}

bool AtomicListConcat3(CallContext& c) {
  TermRef list = c.Arg(0);
  TermRef sep_t = c.Arg(1);
  if (sep_t.IsVar()) c.ThrowInstantiationError();
  std::string sep = AtomicText(c, sep_t);
  std::vector<TermRef> items;
  ListShape shape = WalkList(list, &items);
  bool joinable = shape == ListShape::kProper;
  for (TermRef e : items) joinable = joinable && !e.IsVar();
  if (joinable) {
    std::string out;
    for (size_t i = 0; i < items.size(); ++i) {
      if (i > 0) AppendCharged(out, sep);
      AppendCharged(out, AtomicText(c, items[i]));
    }
    return c.UnifyArg(2, c.MakeAtom(out));
  }
  if (shape == ListShape::kNotList) c.ThrowTypeError("list", list);
  // Split mode: the whole is known, the list is not.
  TermRef whole = c.Arg(2);
  if (whole.IsVar()) c.ThrowInstantiationError();
  if (sep.empty()) c.ThrowDomainError("non_empty_atom", sep_t);
  std::string text = AtomicText(c, whole);
  std::vector<TermRef> parts;
  size_t start = 0;
  while (true) {
    size_t pos = text.find(sep, start);
    if (pos == std::string::npos) {
      parts.push_back(c.MakeAtom(std::string_view(text).substr(start)));
      break;
    }
    parts.push_back(c.MakeAtom(std::string_view(text).substr(start, pos - start)));
    start = pos + sep.size();
  }
  return c.Unify(list, c.MakeList(parts));
}

// text_concat/3: as atom_concat/3, the result is a string if either input is.
Outcome TextConcat(CallContext& c) {
  bool make_string = c.Arg(0).IsString() || c.Arg(1).IsString() || c.Arg(2).IsString();
  return Concat(c, make_string);
}

// ---------------------------------------------------------------------------
// Term <-> text.

bool TermToAtom(CallContext& c, bool make_string, uint32_t term_arg, uint32_t text_arg) {
  TermRef t = c.Arg(term_arg);
  TermRef a = c.Arg(text_arg);
  if (!a.IsVar()) {
    std::string text = TextOrThrow(c, a, make_string ? "string" : "atom");
    return c.Unify(t, c.Parse(text));
  }
  if (t.IsVar() && term_arg == 0 && !make_string) {
    // term_to_atom(T, A) with both unbound: ISO-like instantiation error.
    c.ThrowInstantiationError();
  }
  WriteOptions o;
  o.quoted = true;
  std::string text = c.ToText(t, o);
  return c.Unify(a, make_string ? c.MakeString(text) : c.MakeAtom(text));
}

bool TermToAtom2(CallContext& c) { return TermToAtom(c, false, 0, 1); }
bool TermString2(CallContext& c) { return TermToAtom(c, true, 0, 1); }

// Builds ['X'=_A, ...] from the reader's variable names.
TermRef BindingsList(CallContext& c, const std::vector<std::pair<std::string, TermRef>>& names) {
  std::vector<TermRef> items;
  items.reserve(names.size());
  for (const auto& [name, var] : names) {
    TermRef args[2] = {c.MakeAtom(name), var};
    items.push_back(c.MakeCompound("=", args));
  }
  return c.MakeList(items);
}

// atom_to_term(+Atom, -Term, -Bindings)
bool AtomToTerm(CallContext& c) {
  TermRef a = c.Arg(0);
  if (a.IsVar()) c.ThrowInstantiationError();
  std::string text = TextOrThrow(c, a, "atom");
  std::vector<std::pair<std::string, TermRef>> names;
  TermRef t = c.Parse(text, &names);
  return c.UnifyArg(1, t) && c.UnifyArg(2, BindingsList(c, names));
}

// read_term_from_atom(+Atom, -Term, +Options) and term_string(-T, +S, +Options):
// the variable_names(V) option is honoured.
bool ReadTermFromText(CallContext& c, uint32_t text_arg, uint32_t term_arg) {
  TermRef a = c.Arg(text_arg);
  if (a.IsVar()) c.ThrowInstantiationError();
  std::string text = TextOrThrow(c, a, "atom");
  std::vector<std::pair<std::string, TermRef>> names;
  TermRef t = c.Parse(text, &names);
  if (!c.UnifyArg(term_arg, t)) return false;
  std::vector<TermRef> opts;
  WalkList(c.Arg(2), &opts);
  for (TermRef o : opts) {
    if (o.IsCompound() && o.Arity() == 1 && o.Name() == "variable_names") {
      if (!c.Unify(o.Arg(0), BindingsList(c, names))) return false;
    } else if (o.IsCompound() && o.Arity() == 1 && o.Name() == "variables") {
      std::vector<TermRef> vars;
      for (const auto& nv : names) vars.push_back(nv.second);
      if (!c.Unify(o.Arg(0), c.MakeList(vars))) return false;
    }
  }
  return true;
}

bool ReadTermFromAtom(CallContext& c) { return ReadTermFromText(c, 0, 1); }
bool TermString3(CallContext& c) {
  if (!c.Arg(1).IsVar()) return ReadTermFromText(c, 1, 0);
  return TermToAtom(c, true, 0, 1);
}

// ---------------------------------------------------------------------------
// char_type/2 and code_type/2.

bool IsAlphaCp(char32_t cp) {
  return (cp >= 'a' && cp <= 'z') || (cp >= 'A' && cp <= 'Z') ||
         (cp >= 0xC0 && cp <= 0x24F && cp != 0xD7 && cp != 0xF7) || (cp >= 0x370 && cp <= 0x3FF) ||
         (cp >= 0x400 && cp <= 0x4FF);
}
bool IsDigitCp(char32_t cp) { return cp >= '0' && cp <= '9'; }
bool IsSpaceCp(char32_t cp) {
  return cp == ' ' || cp == '\t' || cp == '\n' || cp == '\r' || cp == '\f' || cp == '\v' ||
         cp == 0xA0;
}
bool IsUpperCp(char32_t cp) { return IsAlphaCp(cp) && ToLower(cp) != cp; }
bool IsLowerCp(char32_t cp) { return IsAlphaCp(cp) && ToUpper(cp) != cp; }
bool IsGraphCp(char32_t cp) { return (cp > 32 && cp < 127) || (cp >= 0xA1 && !IsSpaceCp(cp)); }
bool IsPunctCp(char32_t cp) {
  return IsGraphCp(cp) && !IsAlphaCp(cp) && !IsDigitCp(cp) && cp < 0x250;
}
bool IsSymbolCp(char32_t cp) {
  return cp == '#' || cp == '$' || cp == '&' || cp == '*' || cp == '+' || cp == '-' || cp == '.' ||
         cp == '/' || cp == ':' || cp == '<' || cp == '=' || cp == '>' || cp == '?' || cp == '@' ||
         cp == '^' || cp == '~' || cp == '\\';
}

// The type names char_type/2 enumerates, in SWI's order.
const char* const kSimpleTypes[] = {"alnum",
                                    "alpha",
                                    "csym",
                                    "csymf",
                                    "ascii",
                                    "white",
                                    "cntrl",
                                    "digit",
                                    "space",
                                    "end_of_line",
                                    "lower",
                                    "upper",
                                    "punct",
                                    "graph",
                                    "print",
                                    "period",
                                    "quote",
                                    "paren",
                                    "prolog_var_start",
                                    "prolog_atom_start",
                                    "prolog_identifier_continue",
                                    "prolog_symbol",
                                    "newline"};

std::optional<bool> SimpleType(std::string_view t, char32_t cp) {
  if (t == "alnum") return IsAlphaCp(cp) || IsDigitCp(cp);
  if (t == "alpha") return IsAlphaCp(cp);
  if (t == "csym") return IsAlphaCp(cp) || IsDigitCp(cp) || cp == '_';
  if (t == "csymf") return IsAlphaCp(cp) || cp == '_';
  if (t == "ascii") return cp < 128;
  if (t == "white") return cp == ' ' || cp == '\t';
  if (t == "cntrl") return cp < 32 || cp == 127;
  if (t == "digit") return IsDigitCp(cp);
  if (t == "space") return IsSpaceCp(cp);
  if (t == "end_of_line") return cp == '\n' || cp == '\r';
  if (t == "newline") return cp == '\n';
  if (t == "lower") return IsLowerCp(cp);
  if (t == "upper") return IsUpperCp(cp);
  if (t == "punct") return IsPunctCp(cp);
  if (t == "graph") return IsGraphCp(cp);
  if (t == "print") return IsGraphCp(cp) || cp == ' ';
  if (t == "period") return cp == '.' || cp == '!' || cp == '?';
  if (t == "quote") return cp == '\'' || cp == '"' || cp == '`';
  if (t == "paren") return cp == '(' || cp == ')';
  if (t == "prolog_var_start") return IsUpperCp(cp) || cp == '_';
  if (t == "prolog_atom_start") return IsLowerCp(cp);
  if (t == "prolog_identifier_continue") return IsAlphaCp(cp) || IsDigitCp(cp) || cp == '_';
  if (t == "prolog_symbol") return IsSymbolCp(cp);
  return std::nullopt;
}

struct CharTypeState {
  char32_t cp = 0;  // current character (enumerating characters)
  bool enum_chars = false;
  size_t type_index = 0;  // next type (enumerating types)
};

// Checks Type (possibly with an unbound argument) for one character.
// Returns nullopt for an unknown type.
std::optional<bool> CheckType(CallContext& c, TermRef type, char32_t cp, bool as_code) {
  auto make_char = [&](char32_t x) -> TermRef {
    if (as_code) return c.MakeInt(static_cast<int64_t>(x));
    std::string one;
    AppendUtf8(x, &one);
    return c.MakeAtom(one);
  };
  if (type.IsAtom()) return SimpleType(type.AtomText(), cp);
  if (!type.IsCompound() || type.Arity() != 1) return std::nullopt;
  std::string_view n = type.Name();
  TermRef arg = type.Arg(0);
  if (n == "digit") {
    if (!IsDigitCp(cp)) return false;
    return c.Unify(arg, c.MakeInt(static_cast<int64_t>(cp - '0')));
  }
  if (n == "xdigit") {
    int64_t w = IsDigitCp(cp)              ? cp - '0'
                : (cp >= 'a' && cp <= 'f') ? cp - 'a' + 10
                : (cp >= 'A' && cp <= 'F') ? cp - 'A' + 10
                                           : -1;
    if (w < 0) return false;
    return c.Unify(arg, c.MakeInt(w));
  }
  if (n == "upper") {
    if (!IsUpperCp(cp)) return false;
    return c.Unify(arg, make_char(ToLower(cp)));
  }
  if (n == "lower") {
    if (!IsLowerCp(cp)) return false;
    return c.Unify(arg, make_char(ToUpper(cp)));
  }
  if (n == "to_lower") return c.Unify(arg, make_char(ToLower(cp)));
  if (n == "to_upper") return c.Unify(arg, make_char(ToUpper(cp)));
  if (n == "code") return c.Unify(arg, c.MakeInt(static_cast<int64_t>(cp)));
  return std::nullopt;
}

Outcome CharType(CallContext& c, bool as_code) {
  TermRef ch = c.Arg(0);
  TermRef type = c.Arg(1);
  if (c.first_call()) {
    CharTypeState st;
    if (ch.IsVar()) {
      if (type.IsVar()) c.ThrowInstantiationError();
      st.enum_chars = true;
    } else {
      if (as_code) {
        if (!ch.IsInt() || !IsCharCode(ch.IntValue())) c.ThrowTypeError("character_code", ch);
        st.cp = static_cast<char32_t>(ch.IntValue());
      } else {
        if (!ch.IsAtom() || Utf8Length(ch.AtomText()) != 1) c.ThrowTypeError("character", ch);
        st.cp = DecodeUtf8(ch.AtomText())[0];
      }
      if (!type.IsVar()) {
        std::optional<bool> r = CheckType(c, type, st.cp, as_code);
        if (!r) c.ThrowDomainError("char_type", type);
        return *r ? Outcome::kTrue : Outcome::kFail;
      }
    }
    if (!type.IsVar() && !CheckType(c, type, 'a', as_code).has_value()) {
      c.ThrowDomainError("char_type", type);
    }
    c.redo_state() = st;
  }
  auto* st = std::any_cast<CharTypeState>(&c.redo_state());
  if (st->enum_chars) {
    // Characters are enumerated over Latin-1 (0..255).
    while (st->cp <= 255) {
      char32_t cp = st->cp++;
      TermRef x = as_code ? c.MakeInt(static_cast<int64_t>(cp)) : [&] {
        std::string one;
        AppendUtf8(cp, &one);
        return c.MakeAtom(one);
      }();
      std::optional<bool> r = CheckType(c, type, cp, as_code);
      if (r && *r && c.Unify(ch, x)) return Outcome::kRetry;
    }
    return Outcome::kFail;
  }
  constexpr size_t kTypes = sizeof(kSimpleTypes) / sizeof(kSimpleTypes[0]);
  static const char* const kArgTypes[] = {"digit",    "xdigit",   "upper", "lower",
                                          "to_lower", "to_upper", "code"};
  constexpr size_t kAll = kTypes + sizeof(kArgTypes) / sizeof(kArgTypes[0]);
  while (st->type_index < kAll) {
    size_t i = st->type_index++;
    TermRef t;
    if (i < kTypes) {
      t = c.MakeAtom(kSimpleTypes[i]);
    } else {
      TermRef v = c.MakeVar();
      t = c.MakeCompound(kArgTypes[i - kTypes], std::span<const TermRef>(&v, 1));
    }
    std::optional<bool> r = CheckType(c, t, st->cp, as_code);
    if (r && *r && c.Unify(type, t)) return Outcome::kRetry;
  }
  return Outcome::kFail;
}

Outcome CharTypeFn(CallContext& c) { return CharType(c, false); }
Outcome CodeTypeFn(CallContext& c) { return CharType(c, true); }

}  // namespace

void RegisterAtomBuiltins(BuiltinRegistry& r) {
  r.AddDet("atom_codes", 2, AtomCodes);
  r.AddDet("atom_chars", 2, AtomChars);
  r.AddDet("char_code", 2, CharCode);
  r.AddDet("atom_length", 2, AtomLength);
  r.AddNondet("atom_concat", 3, AtomConcat);
  r.AddNondet("sub_atom", 5, SubAtom);
  r.AddDet("number_codes", 2, NumberCodes);
  r.AddDet("number_chars", 2, NumberChars);
  r.AddDet("atom_number", 2, AtomNumber);
  r.AddDet("atom_string", 2, AtomString);
  r.AddDet("number_string", 2, NumberString);
  r.AddDet("atom_to_term", 3, AtomToTerm);
  r.AddDet("term_to_atom", 2, TermToAtom2);
  r.AddDet("term_string", 2, TermString2);
  r.AddDet("term_string", 3, TermString3);
  r.AddDet("read_term_from_atom", 3, ReadTermFromAtom);
  r.AddDet("upcase_atom", 2, UpcaseAtom);
  r.AddDet("downcase_atom", 2, DowncaseAtom);
  r.AddDet("string_upper", 2, StringUpper);
  r.AddDet("string_lower", 2, StringLower);
  r.AddNondet("string_concat", 3, StringConcat);
  r.AddDet("string_chars", 2, StringChars);
  r.AddDet("string_codes", 2, StringCodes);
  r.AddDet("string_to_atom", 2, StringToAtom);
  r.AddDet("string_length", 2, StringLength);
  r.AddDet("string_code", 3, StringCode);
  r.AddNondet("sub_string", 5, SubString);
  r.AddDet("split_string", 4, SplitString);
  r.AddDet("atomic_list_concat", 2, AtomicListConcat2);
  r.AddDet("atomic_list_concat", 3, AtomicListConcat3);
  r.AddNondet("text_concat", 3, TextConcat);
  r.AddDet("text_to_string", 2, TextToString);
  r.AddNondet("char_type", 2, CharTypeFn);
  r.AddNondet("code_type", 2, CodeTypeFn);
}

}  // namespace somkb::engine::library
