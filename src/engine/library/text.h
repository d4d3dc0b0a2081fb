// SPDX-License-Identifier: BSD-3-Clause
//
// Helpers shared by the library's C++ builtins: UTF-8 code points, the
// "text" arguments SWI-Prolog accepts (atom, string, number, code or char
// list), proper-list walking with ISO errors, and the number syntax of
// number_codes/2 and atom_number/2.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "somkb/engine/builtin.h"

namespace somkb::engine::library {

// Decodes UTF-8 into code points (an invalid byte decodes as itself).
std::u32string DecodeUtf8(std::string_view text);
// Appends the UTF-8 encoding of `code` to `out`.
void AppendUtf8(char32_t code, std::string* out);
std::string EncodeUtf8(std::u32string_view codes);
// Number of code points of a UTF-8 text.
size_t Utf8Length(std::string_view text);
// True if `code` is a valid Unicode scalar value (a character code).
inline bool IsCharCode(int64_t code) {
  return code >= 0 && code <= 0x10FFFF && !(code >= 0xD800 && code <= 0xDFFF);
}

// What WalkList found.
enum class ListShape { kProper, kPartial, kNotList };
// Collects the elements of `list` into `items` (if not null) up to its tail.
ListShape WalkList(TermRef list, std::vector<TermRef>* items);
// Elements of a proper list; throws instantiation_error on a partial list
// and type_error(list, List) on anything else.
std::vector<TermRef> ProperList(CallContext& c, TermRef list);

// Which kinds of term TextOf accepts.
enum TextKinds : unsigned {
  kTextAtom = 1,
  kTextString = 2,
  kTextNumber = 4,
  kTextCodes = 8,
  kTextChars = 16,
  kTextAny = 31,
};
// The text of `t` if it is one of `kinds`, else nullopt. A variable, or a
// list with a variable element or tail, gives nullopt too: callers decide
// which error that is.
std::optional<std::string> TextOf(CallContext& c, TermRef t, unsigned kinds = kTextAny);
// As TextOf, but raises instantiation_error for a variable (or partial list)
// and type_error(type, t) for anything else.
std::string TextOrThrow(CallContext& c,
                        TermRef t,
                        std::string_view type,
                        unsigned kinds = kTextAny);

// Text of a number as write/1 prints it.
std::string NumberText(CallContext& c, TermRef number);

// A code list, char list, atom or string built from UTF-8 text.
// out += part, charging the text held against the query's memory budget
// (every 64 KiB) and polling its limits: for texts built from many parts.
void AppendCharged(std::string& out, std::string_view part);

TermRef MakeCodes(CallContext& c, std::string_view text);
TermRef MakeChars(CallContext& c, std::string_view text);

// Converts a proper list of codes (as_codes) or one-char atoms to UTF-8,
// with ISO errors: instantiation_error for a partial list or variable
// element, type_error(list, L) for a non-list, representation_error
// (character_code) for a bad code and type_error(character, E) for a bad char.
std::string CodesToText(CallContext& c, TermRef list);
std::string CharsToText(CallContext& c, TermRef list);

// Parses Prolog number syntax (optional leading layout and sign, integers in
// decimal, 0x 0o 0b, 0'c and R'digits radix form; floats with a fraction
// and/or exponent, 1.0Inf, 1.5NaN). Returns nullopt if `text` is not exactly
// one number; *overflow is set when an integer does not fit in 64 bits.
struct ParsedNumber {
  bool is_float = false;
  int64_t i = 0;
  double f = 0;
};
std::optional<ParsedNumber> ParseNumber(std::string_view text, bool* overflow = nullptr);
// The parsed number as a term, or a syntax_error(illegal_number) exception.
TermRef ParseNumberOrThrow(CallContext& c, std::string_view text);
TermRef MakeNumber(CallContext& c, const ParsedNumber& n);

}  // namespace somkb::engine::library
