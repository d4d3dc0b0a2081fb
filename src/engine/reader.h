// SPDX-License-Identifier: BSD-3-Clause
//
// The reader: standard Prolog text to terms. Operators come from an OpTable
// (op/3); "..." follows the double_quotes flag. On a syntax error the reader
// reports file:line:column and what it expected, then skips to the end of
// that clause so that loading can go on.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "engine/cells.h"
#include "engine/ops.h"

namespace somkb::engine::internal {

enum class DoubleQuotes : uint8_t { kCodes, kChars, kAtom, kString };

struct ReadOptions {
  DoubleQuotes double_quotes = DoubleQuotes::kString;
  DoubleQuotes back_quotes = DoubleQuotes::kCodes;
};

struct SyntaxError {
  int line = 0;
  int column = 0;
  std::string message;  // "operator expected", "unbalanced ')'", ...
  // The text ended inside a term (a quoted item, a block comment or a clause
  // without its '.'): more input may complete it (read/1 from a terminal).
  bool incomplete = false;
};

// One clause or term read from the text.
struct ReadTerm {
  Cell term;
  std::vector<std::pair<std::string, Cell>> var_names;  // named variables, first occurrence order
  std::vector<std::string> singletons;                  // named variables seen once (not _X)
  int line = 0;                                         // where the term starts
  int column = 0;
};

class Reader {
 public:
  Reader(std::string_view text, const OpTable& ops, ReadOptions options);

  // Reads the next term ending with '.' into `store`. Returns 1 on success,
  // 0 at the end of the text, -1 on a syntax error (filled into *error; the
  // reader has skipped past the bad clause).
  int Next(Store& store, ReadTerm* out, SyntaxError* error);

  // Reads the whole text as one term (no '.' needed; a final '.' is allowed).
  bool ReadSingle(Store& store, ReadTerm* out, SyntaxError* error);

  bool AtEnd();
  void set_options(ReadOptions options) { options_ = options; }
  // Bytes of the text consumed so far.
  size_t consumed() const { return pos_; }

 private:
  struct Impl;
  std::string_view text_;
  const OpTable& ops_;
  ReadOptions options_;
  size_t pos_ = 0;
  int line_ = 1;
  int col_ = 1;
  friend struct Impl;
};

}  // namespace somkb::engine::internal
