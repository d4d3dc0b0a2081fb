// SPDX-License-Identifier: BSD-3-Clause
//
// Runs the INRIA ISO conformance suite (one file per builtin of
// `[Goal, Expected].` vectors) against the somkb engine. Each file runs in a
// fresh Engine with the suite's driver (inriasuite_driver.pl) consulted, its
// vectors in order (the database vectors depend on it), each under an
// inference and time budget. Used by the ctest (inriasuite_test.cc) and the
// tools/conformance command (conformance_main.cc).
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "somkb/base/result.h"

namespace somkb::conformance {

// The outcome of one vector.
struct VectorResult {
  enum class Outcome { kPass, kFail, kSkip };
  std::string file;  // suite file name, e.g. "atom_length"
  int index = 0;     // 1-based position of the vector in its file
  std::string text;  // the vector's source text
  Outcome outcome = Outcome::kFail;
  std::string detail;  // why it failed or was skipped
  // "atom_length:5", the key known_failures.txt uses.
  std::string Key() const { return file + ":" + std::to_string(index); }
};

// Splits Prolog text into clause texts (without the end '.'), skipping
// comments; quoted atoms, strings and 0'c literals are respected.
std::vector<std::string> SplitClauses(std::string_view text);

// Files whose vectors need stream I/O or end the process, with the reason.
const std::map<std::string, std::string>& SkippedFiles();

// Runs every vector of one suite file. NotFound if it cannot be read.
Result<std::vector<VectorResult>> RunSuiteFile(const std::filesystem::path& file);

// The suite files of `dir` (every regular file but LICENSE-NOTE.txt), sorted.
Result<std::vector<std::filesystem::path>> SuiteFiles(const std::filesystem::path& dir);

// known_failures.txt: "file:index reason" lines; '#' starts a comment.
// Maps the key to the reason. InvalidArgument names the bad line.
Result<std::map<std::string, std::string>> ReadKnownFailures(const std::filesystem::path& path);

}  // namespace somkb::conformance
