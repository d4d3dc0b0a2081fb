// SPDX-License-Identifier: BSD-3-Clause
//
// `somkb query --timeout` holds inside long builtins (issue 13): each goal
// below spends its time inside one builtin call (a sort, a write, an atom
// built, a table, ...) rather than in many inferences; each must stop with a
// time-limit error (exit 2) shortly after the limit, and the issue's cyclic
// cases answer finitely.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "cli/run_somkb.h"

namespace {

namespace fs = std::filesystem;
using somkb::cli_testing::Outcome;
using somkb::cli_testing::RunSomkb;

class QueryLimitsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("somkb_cli_limits_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  Outcome Query(const std::string& goal, const std::string& timeout_s) {
    return RunSomkb(SOMKB_EXE, {"query", goal, "--timeout", timeout_s}, dir_);
  }
  fs::path dir_;
};

TEST_F(QueryLimitsTest, TimeoutHoldsInsideLongBuiltins) {
  const char* goals[] = {
      "numlist(1, 300000, L0), reverse(L0, L), between(1, inf, _), msort(L, _), fail",
      "findall(X-a, between(1, 100000, X), L), between(1, inf, _), keysort(L, _), fail",
      "length(L, 200000), maplist(=(abc), L), between(1, inf, _), atomic_list_concat(L, _), fail",
      "between(1, inf, _), format(atom(_), '~*c', [999999, 0'x]), fail",
      "numlist(1, 300000, L), between(1, inf, _), with_output_to(string(_), write(L)), fail",
      "findall(X, between(1, inf, X), _)",
      "X = f(X), Y = f(Y), between(1, inf, _), X == Y, fail",
  };
  // The CLI's start (opening a memory KB with the ontology) comes on top of the limit.
  const Outcome warm = Query("true", "5");
  ASSERT_EQ(warm.code, 0) << warm.err;
  for (const char* goal : goals) {
    SCOPED_TRACE(goal);
    const auto t0 = std::chrono::steady_clock::now();
    const Outcome r = Query(goal, "0.5");
    const auto ms =
        std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now() - t0)
            .count();
    EXPECT_EQ(r.code, 2) << r.out << r.err;
    EXPECT_TRUE(r.err.find("time") != std::string::npos ||
                r.err.find("resource") != std::string::npos)
        << r.err;
    std::printf("[ limit ] somkb query --timeout 0.5: %lld ms in all: %s\n",
                static_cast<long long>(ms), goal);
    EXPECT_LT(ms, 500 + 4000) << "start-up included";
  }
}

TEST_F(QueryLimitsTest, IssueCyclicCasesAnswer) {
  Outcome w = Query("X = f(X), write(X), nl", "5");
  EXPECT_EQ(w.code, 0) << w.err;
  EXPECT_NE(w.out.find("@(S_1,[S_1=f(S_1)])"), std::string::npos) << w.out;
  Outcome c = Query("X = f(X), copy_term(X, Y)", "5");
  EXPECT_EQ(c.code, 0) << c.err;
  Outcome a = Query("X = f(X), assertz(p(X))", "3");
  EXPECT_EQ(a.code, 2);
  EXPECT_NE(a.err.find("cyclic_term"), std::string::npos) << a.err;
}

}  // namespace
