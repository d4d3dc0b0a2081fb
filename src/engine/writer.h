// SPDX-License-Identifier: BSD-3-Clause
//
// The term writer behind write/1, print/1, writeq/1, write_canonical/1,
// write_term/2 and TermRef::ToString(): operators, lists, {}, quoting and
// spacing as SWI-Prolog writes them.
#pragma once

#include <string>
#include <string_view>
#include <unordered_map>

#include "engine/cells.h"
#include "engine/ops.h"
#include "somkb/engine/term.h"

namespace somkb::engine::internal {

// Appends the text of term `t` (cells in `s`) to `out`.
void WriteTerm(
    std::string& out, const Store& s, Cell t, const WriteOptions& options, const OpTable& ops);
// As above, as an operand of priority `priority` (699: the right side of
// X = ...), with variables named by `var_names` (cell index -> name).
void WriteTerm(std::string& out,
               const Store& s,
               Cell t,
               const WriteOptions& options,
               const OpTable& ops,
               int priority,
               const std::unordered_map<uint64_t, std::string>* var_names);

// The shortest text that reads back as the same double, always with a dot
// or an exponent (1.0, 1.0e22, 0.1), as SWI-Prolog writes floats.
std::string FormatFloat(double v);

// The atom as writeq writes it: quoted with escapes when needed.
void AppendAtom(std::string& out, std::string_view name, bool quoted);
// True if the atom needs quotes to read back.
bool AtomNeedsQuotes(std::string_view name);

// The default operator table (for TermRef::ToString outside any engine).
const OpTable& DefaultOps();

}  // namespace somkb::engine::internal
