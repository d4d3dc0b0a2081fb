// SPDX-License-Identifier: BSD-3-Clause
//
// somkb_conformance [DIR] [-v]: runs the INRIA ISO suite in DIR (default
// ../shared/conformance/inriasuite beside the source tree), prints one row
// per file and the closing line "inriasuite: P passed, F failed, S skipped".
// -v also prints each failing vector with what the engine gave. Failures
// listed in tests/conformance/known_failures.txt are marked "known".
// Exit status: 0 when every failure is a known one, 1 otherwise, 2 on bad use.
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <string>

#include "conformance/inriasuite_runner.h"

int main(int argc, char** argv) {
  using somkb::conformance::VectorResult;
  std::filesystem::path dir =
      std::filesystem::path(SOMKB_SHARED_DIR) / "conformance" / "inriasuite";
  bool verbose = false;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "-v" || a == "--verbose") {
      verbose = true;
    } else if (a == "-h" || a == "--help") {
      std::cout << "usage: somkb_conformance [DIR] [-v]\n";
      return 0;
    } else {
      dir = a;
    }
  }
  auto files = somkb::conformance::SuiteFiles(dir);
  if (!files.ok()) {
    std::cerr << "somkb_conformance: " << files.status().message()
              << "\n  give the folder of the INRIA suite files as the first argument\n";
    return 2;
  }
  std::map<std::string, std::string> known;
  auto known_or = somkb::conformance::ReadKnownFailures(
      std::filesystem::path(SOMKB_SOURCE_DIR) / "tests" / "conformance" / "known_failures.txt");
  if (known_or.ok()) {
    known = *known_or;
  } else {
    std::cerr << "warning: " << known_or.status().message() << "\n";
  }
  int passed = 0, failed = 0, skipped = 0, unexpected = 0;
  std::printf("%-22s %6s %6s %6s %6s\n", "file", "pass", "fail", "skip", "known");
  std::string failures;
  for (const auto& file : *files) {
    auto results = somkb::conformance::RunSuiteFile(file);
    if (!results.ok()) {
      std::cerr << file.string() << ": " << results.status().message() << "\n";
      ++unexpected;
      continue;
    }
    int p = 0, f = 0, s = 0, k = 0;
    for (const VectorResult& r : *results) {
      switch (r.outcome) {
        case VectorResult::Outcome::kPass:
          ++p;
          break;
        case VectorResult::Outcome::kSkip:
          ++s;
          break;
        case VectorResult::Outcome::kFail: {
          ++f;
          bool is_known = known.count(r.Key()) > 0;
          if (is_known)
            ++k;
          else
            ++unexpected;
          if (verbose) {
            failures += r.Key() + (is_known ? " (known: " + known[r.Key()] + ")" : " (NEW)") +
                        "\n    " + r.text + "\n    got: " + r.detail + "\n";
          }
          break;
        }
      }
    }
    std::printf("%-22s %6d %6d %6d %6d\n", file.filename().string().c_str(), p, f, s, k);
    passed += p;
    failed += f;
    skipped += s;
  }
  if (!failures.empty()) std::cout << "\nfailures:\n" << failures << "\n";
  double rate = passed + failed > 0 ? 100.0 * passed / (passed + failed) : 0.0;
  std::printf("pass rate (vectors without stream I/O): %.1f%%\n", rate);
  std::printf("inriasuite: %d passed, %d failed, %d skipped\n", passed, failed, skipped);
  return unexpected == 0 ? 0 : 1;
}
