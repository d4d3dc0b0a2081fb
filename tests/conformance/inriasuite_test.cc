// SPDX-License-Identifier: BSD-3-Clause
//
// The INRIA ISO conformance suite as a ctest: every vector that fails must be
// listed in known_failures.txt with a reason, and every listed vector must
// still fail, so the list is exactly today's failures.
#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <string>

#include "conformance/inriasuite_runner.h"

namespace somkb::conformance {
namespace {

std::filesystem::path SuiteDir() {
  return std::filesystem::path(SOMKB_SHARED_DIR) / "conformance" / "inriasuite";
}

std::filesystem::path KnownFailuresPath() {
  return std::filesystem::path(SOMKB_SOURCE_DIR) / "tests" / "conformance" / "known_failures.txt";
}

TEST(SplitClausesTest, RespectsQuotesCommentsAndCharLiterals) {
  auto c = SplitClauses(
      "/* c. */ [a, 'x. y', \"s. \", 0'., 0' ]. % t.\n[X =.. Y, 0''', '\\'.' ].\n"
      "[C <-- '\\xa3\\']. [end].");
  ASSERT_EQ(c.size(), 4u);
  EXPECT_EQ(c[0], "[a, 'x. y', \"s. \", 0'., 0' ]");
  EXPECT_EQ(c[1], "[X =.. Y, 0''', '\\'.' ]");
  EXPECT_EQ(c[2], "[C <-- '\\xa3\\']");
  EXPECT_EQ(c[3], "[end]");
}

TEST(KnownFailuresTest, ReadsKeysAndReasons) {
  auto known = ReadKnownFailures(KnownFailuresPath());
  ASSERT_TRUE(known.ok()) << known.status();
  for (const auto& [key, reason] : *known) {
    EXPECT_NE(key.find(':'), std::string::npos) << key;
    EXPECT_FALSE(reason.empty()) << key;
  }
}

TEST(InriaSuiteTest, NoFailureOutsideKnownFailures) {
  if (!std::filesystem::exists(SuiteDir())) {
    GTEST_SKIP() << "INRIA suite not found at " << SuiteDir() << " (../shared is absent)";
  }
  auto known = ReadKnownFailures(KnownFailuresPath());
  ASSERT_TRUE(known.ok()) << known.status();
  auto files = SuiteFiles(SuiteDir());
  ASSERT_TRUE(files.ok()) << files.status();
  int passed = 0, failed = 0, skipped = 0;
  std::map<std::string, std::string> fixed;  // known failures that now pass
  for (const auto& file : *files) {
    auto results = RunSuiteFile(file);
    ASSERT_TRUE(results.ok()) << results.status();
    for (const VectorResult& r : *results) {
      switch (r.outcome) {
        case VectorResult::Outcome::kPass:
          ++passed;
          if (known->count(r.Key())) fixed[r.Key()] = r.text;
          break;
        case VectorResult::Outcome::kSkip:
          ++skipped;
          break;
        case VectorResult::Outcome::kFail:
          ++failed;
          EXPECT_TRUE(known->count(r.Key()))
              << r.Key() << " fails and is not in known_failures.txt\n  vector: " << r.text
              << "\n  got: " << r.detail;
          break;
      }
    }
  }
  // A listed vector that passes is a stale entry: the list must state exactly
  // what fails today, or a regression could hide behind it later.
  for (const auto& [key, text] : fixed) {
    ADD_FAILURE() << key << " passes now; remove it from known_failures.txt (" << text << ")";
  }
  std::cout << "inriasuite: " << passed << " passed, " << failed << " failed, " << skipped
            << " skipped\n";
  // Issue 3 aims at >= 95% of the vectors that need no stream I/O; the rate is
  // printed (tools/conformance shows it too), the gate is the list above.
  std::cout << "pass rate: " << (passed + failed > 0 ? 100.0 * passed / (passed + failed) : 0.0)
            << "%\n";
}

}  // namespace
}  // namespace somkb::conformance
