// SPDX-License-Identifier: BSD-3-Clause
//
// Registration functions of the library's builtin families; library.cc
// calls each from RegisterLibraryBuiltins().
#pragma once

#include "somkb/engine/builtin.h"

namespace somkb::engine::library {

// atom_codes/2 ... sub_atom/5, strings, term_to_atom/2, char_type/2 (atoms.cc).
void RegisterAtomBuiltins(BuiltinRegistry& registry);
// msort/2, sort/2, sort/4, keysort/2 (sort.cc).
void RegisterSortBuiltins(BuiltinRegistry& registry);
// '$sum_numbers'/2, '$max_numbers'/2, '$min_numbers'/2 (lists.cc).
void RegisterListBuiltins(BuiltinRegistry& registry);
// format/1,2,3 (format.cc).
void RegisterFormatBuiltins(BuiltinRegistry& registry);
// open/3,4, close/1,2, read_term/3, read_line_to_codes/2,3 & co (streams.cc).
void RegisterStreamBuiltins(BuiltinRegistry& registry);
// setenv/2, unsetenv/1, crypt/2, process_create/3, process_wait/2,3 (system.cc).
void RegisterSystemBuiltins(BuiltinRegistry& registry);
// prolog_current_frame/1, prolog_frame_attribute/3 (frames.cc).
void RegisterFrameBuiltins(BuiltinRegistry& registry);
// http_open/3 (http_open.cc).
void RegisterHttpOpenBuiltins(BuiltinRegistry& registry);

}  // namespace somkb::engine::library
