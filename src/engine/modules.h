// SPDX-License-Identifier: BSD-3-Clause
//
// Where use_module/1,2, ensure_loaded/1 and consult/1 find a source for
// code written for SWI-Prolog: library(semweb/rdf_db) and the other SWI
// libraries somkb provides as built-ins, library(Name) on the
// library_directory/1 path, Alias(Path) through file_search_path/2, and
// plain paths relative to the file being consulted.
#pragma once

#include <any>
#include <string>
#include <string_view>
#include <vector>

#include "somkb/engine/engine.h"

namespace somkb::engine::internal {

struct ResolvedSource {
  enum class Kind { kFile, kBuiltin, kMissing } kind = Kind::kMissing;
  std::string path;  // kFile: absolute, normalised
};

// True for SWI-Prolog library names that somkb's built-ins stand for.
bool IsBuiltinLibrary(std::string_view name);

// Resolves `spec` (an atom, a string, library(X) or Alias(X)) against the
// file being consulted (or the working directory).
ResolvedSource ResolveSource(Engine* engine, TermRef spec);

// The files being consulted by this thread, innermost last.
std::vector<std::string>& ConsultStack();
// The user context of the query that called consult/use_module (nullptr when
// the embedder consults): the consulted file's directives run with it.
const std::any*& ConsultContext();

}  // namespace somkb::engine::internal
