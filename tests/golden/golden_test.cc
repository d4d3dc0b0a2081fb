// SPDX-License-Identifier: BSD-3-Clause
//
// Golden queries: every queries/NAME.pl (comment lines start with %) runs on
// the demo kitchen (data/kitchen.ttl) and its text answer, printed as
// `somkb query` prints it, must equal queries/NAME.expected.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "somkb/reason/knowledge_base.h"

namespace somkb::reason {
namespace {

namespace fs = std::filesystem;

std::string ReadFile(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The goal of a query file: its lines that are not comments, joined.
std::string GoalOf(const std::string& text) {
  std::stringstream in(text);
  std::string line, goal;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '%') continue;
    goal += line + " ";
  }
  return goal;
}

// The answer as `somkb query` prints it in text form.
std::string Answer(const KnowledgeBase& kb, const std::string& goal) {
  auto answers = kb.Ask(goal);
  if (!answers.ok()) return "error: " + answers.status().ToString() + "\n";
  std::string out;
  Solution s;
  std::vector<Solution> all;
  while (true) {
    auto more = (*answers)->Next(&s);
    if (!more.ok()) return out + "error: " + more.status().ToString() + "\n";
    if (!*more) break;
    all.push_back(s);
  }
  if (all.empty()) return "false.\n";
  for (size_t i = 0; i < all.size(); ++i) {
    out += all[i].ToText() + (i + 1 == all.size() ? ".\n" : " ;\n");
  }
  return out;
}

std::vector<std::string> QueryNames() {
  std::vector<std::string> names;
  const fs::path dir = fs::path(SOMKB_SOURCE_DIR) / "queries";
  if (!fs::exists(dir)) return names;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() == ".pl" &&
        fs::exists(fs::path(e.path()).replace_extension(".expected"))) {
      names.push_back(e.path().stem().string());
    }
  }
  std::sort(names.begin(), names.end());
  return names;
}

class GoldenQuery : public ::testing::TestWithParam<std::string> {
 protected:
  static void SetUpTestSuite() {
    auto kb = KnowledgeBase::OpenMemory();
    ASSERT_TRUE(kb.ok()) << kb.status();
    auto loaded = (*kb)->Load(fs::path(SOMKB_SOURCE_DIR) / "data" / "kitchen.ttl");
    ASSERT_TRUE(loaded.ok()) << loaded.status();
    kb_ = std::move(kb).value().release();
  }
  static void TearDownTestSuite() {
    delete kb_;
    kb_ = nullptr;
  }
  static KnowledgeBase* kb_;
};
KnowledgeBase* GoldenQuery::kb_ = nullptr;

TEST_P(GoldenQuery, AnswerMatchesExpected) {
  ASSERT_NE(kb_, nullptr);
  const fs::path base = fs::path(SOMKB_SOURCE_DIR) / "queries" / GetParam();
  const std::string goal = GoalOf(ReadFile(base.string() + ".pl"));
  const std::string expected = ReadFile(base.string() + ".expected");
  EXPECT_EQ(Answer(*kb_, goal), expected) << "query: " << goal;
}

INSTANTIATE_TEST_SUITE_P(Queries,
                         GoldenQuery,
                         ::testing::ValuesIn(QueryNames()),
                         [](const ::testing::TestParamInfo<std::string>& p) { return p.param; });

}  // namespace
}  // namespace somkb::reason
