// SPDX-License-Identifier: BSD-3-Clause
//
// Cyclic terms (rational trees) and limits inside long builtins (issue 13
// items 1-3): every case either answers finitely, as SWI-Prolog 9 does, or
// raises an ISO error; nothing crashes, recurses without bound or spins past
// the query's time limit. unify_with_occurs_check/2 is per call.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <string>
#include <thread>

#include "engine_test_util.h"

namespace somkb::engine {
namespace {

using testing::EngineFixture;

class CyclicTest : public EngineFixture {};

TEST_F(CyclicTest, WriteUsesSwiCycleNotation) {
  EXPECT_EQ(Output("X = f(X), write(X)"), "@(S_1,[S_1=f(S_1)])");
  EXPECT_EQ(Output("X = f(X), print(X)"), "@(S_1,[S_1=f(S_1)])");
  EXPECT_EQ(Output("X = f(X), writeq([X])"), "@([S_1],[S_1=f(S_1)])");
  EXPECT_EQ(Output("X = f(X, Y), Y = g(X), write(X)"), "@(S_1,[S_1=f(S_1,g(S_1))])");
  EXPECT_EQ(Output("L = [a|L], write(L)"), "@(S_1,[S_1=[a|S_1]])");
  // Acyclic terms with sharing are written in full, as before.
  EXPECT_EQ(Output("A = g(x), write(f(A, A, A))"), "f(g(x),g(x),g(x))");
}

TEST_F(CyclicTest, AnswerBindingIsFinite) {
  std::string a = Once("X = f(X)");
  EXPECT_EQ(a, "X = @(S_1,[S_1=f(S_1)])");
}

TEST_F(CyclicTest, UnifyAndCompareTerminate) {
  EXPECT_EQ(Once("X = f(X), Y = f(Y), X == Y"), Once("X = f(X), Y = f(Y), true"));
  EXPECT_NE(Once("X = f(X), Y = f(Y), X = Y"), "false");
  EXPECT_NE(Once("X = f(X), Y = f(f(Y)), X == Y"), "false");
  EXPECT_EQ(Once("X = f(X), Y = f(Y, a), X == Y"), "false");
  EXPECT_EQ(Once("X = f(X, a), Y = f(Y, b), X = Y"), "false");
  EXPECT_EQ(Once("X = f(X), compare(O, X, g(a)), O == (<)"), Once("X = f(X), O = (<), true"));
  EXPECT_EQ(Once("X = f(X), unify_with_occurs_check(X, f(X))"),
            Once("X = f(X), true"));  // already a rational tree: no new binding
}

TEST_F(CyclicTest, CopyFindallAndChecks) {
  EXPECT_EQ(Once("X = f(X), copy_term(X, Y), cyclic_term(Y), X == Y, Y = f(Z), Z == Y"),
            Once("X = f(X), copy_term(X, Y), Y = f(Z), true"));
  EXPECT_NE(Once("X = f(X), findall(X, true, [Y]), cyclic_term(Y), X == Y"), "false");
  EXPECT_EQ(Once("acyclic_term(f(A, g(A, [1,2])))"), "true");
  EXPECT_EQ(Once("cyclic_term(f(_, g(a)))"), "false");
  EXPECT_EQ(Once("X = f(X), acyclic_term(X)"), "false");
  EXPECT_EQ(Once("X = [1,2|X], term_variables(X, Vs), Vs == [], ground(X)"),
            Once("X = [1,2|X], Vs = [], true"));
  EXPECT_EQ(Once("L = [a|L], is_list(L)"), "false");
  EXPECT_EQ(Once("L = [a|L], length(L, _)"), "false");
}

TEST_F(CyclicTest, AssertRefusesCyclicClause) {
  EXPECT_EQ(Once("X = f(X), catch(assertz(p(X)), error(E, _), true)"),
            Once("X = f(X), E = representation_error(cyclic_term)"));
  EXPECT_EQ(Once("X = f(X), catch(asserta((q :- r(X))), error(E, _), true)"),
            Once("X = f(X), E = representation_error(cyclic_term)"));
  EXPECT_EQ(Once("\\+ catch(p(_), _, fail)"), "true");  // nothing half-added
}

// Before the fix these spun (==, =), ran for a minute (copy_term) or grew
// to gigabytes (assertz) past their time limit. Each now answers well
// within a 2 s limit; none needs it.
TEST_F(CyclicTest, IssueCasesAnswerWithinTheirLimit) {
  const char* goals[] = {
      "X = f(X), Y = f(Y), X == Y",
      "X = f(X), Y = f(Y), X = Y",
      "X = f(X), copy_term(X, Y)",
      "X = f(X), catch(assertz(p(X)), _, true)",
      "X = f(X), with_output_to(string(_), write(X))",
  };
  for (const char* goal : goals) {
    SCOPED_TRACE(goal);
    QueryOptions o;
    o.limits.timeout = std::chrono::milliseconds(2000);
    auto t0 = std::chrono::steady_clock::now();
    std::string answer = Once(goal, std::move(o));
    auto ms =
        std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now() - t0)
            .count();
    EXPECT_EQ(answer.find("error"), std::string::npos) << answer;
    EXPECT_LT(ms, 2000);
  }
}

// One == on two long lists is one inference: the time limit must hold inside
// it, not only every few thousand inferences (which would take seconds here).
TEST_F(CyclicTest, TimeLimitHoldsInsideLongComparisons) {
  QueryOptions o;
  o.limits.timeout = std::chrono::milliseconds(300);
  auto t0 = std::chrono::steady_clock::now();
  std::string answer =
      Once("numlist(1, 200000, A), numlist(1, 200000, B), between(1, inf, _), A == B, fail",
           std::move(o));
  auto ms =
      std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now() - t0)
          .count();
  EXPECT_NE(answer.find("resource_error(time)"), std::string::npos) << answer;
  // The limit plus generous slack for a loaded machine; without the polls
  // inside Compare this runs 4096 comparisons (seconds) before the check.
  EXPECT_LT(ms, 300 + 1500);
}

TEST_F(CyclicTest, TimeLimitHoldsInsideLongCopies) {
  QueryOptions o;
  o.limits.timeout = std::chrono::milliseconds(300);
  auto t0 = std::chrono::steady_clock::now();
  std::string answer =
      Once("numlist(1, 200000, A), between(1, inf, _), copy_term(A-_, _), fail", std::move(o));
  auto ms =
      std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now() - t0)
          .count();
  EXPECT_NE(answer.find("resource_error(time)"), std::string::npos) << answer;
  EXPECT_LT(ms, 300 + 1500);
}

// Issue 13 item 3: unify_with_occurs_check/2 used to set the program-wide
// occurs_check flag for the duration of the call, so a concurrent query's
// X = f(X) could fail. It is now per call of one query.
TEST_F(CyclicTest, OccursCheckCallDoesNotLeakToOtherQueries) {
  std::atomic<bool> stop{false};
  std::atomic<int> checker_runs{0};
  std::thread checker([&] {
    while (!stop.load()) {
      auto q = engine_->StartQuery(
          "numlist(1, 20000, L), between(1, 20, _), unify_with_occurs_check(_, f(L)), fail ; true");
      if (q.ok()) (void)q->Next();
      checker_runs.fetch_add(1);
    }
  });
  int wrong = 0;
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  for (int i = 0;
       i < 300 || (checker_runs.load() < 20 && std::chrono::steady_clock::now() < give_up); ++i) {
    // Succeeds only if some X = f(X) failed, i.e. saw the occurs check on.
    auto q = engine_->StartQuery("between(1, 2000, _), \\+ X = f(X)");
    ASSERT_TRUE(q.ok());
    Result<bool> r = q->Next();
    if (!r.ok() || *r) ++wrong;
  }
  stop.store(true);
  checker.join();
  EXPECT_GT(checker_runs.load(), 0);
  EXPECT_EQ(wrong, 0);
  // And the call itself still checks.
  EXPECT_EQ(Once("unify_with_occurs_check(X, f(X))"), "false");
  EXPECT_EQ(Once("X = f(X), true"), "X = @(S_1,[S_1=f(S_1)])");
}

}  // namespace
}  // namespace somkb::engine

namespace somkb::engine {
namespace {

// What JSON encoders (reason's ToValue) walk: a finite form of a cyclic answer.
TEST_F(CyclicTest, FiniteFormOfACyclicAnswerIsAcyclic) {
  auto q = engine_->StartQuery("X = f(X, Y), Y = g(X), Z = h(1)");
  ASSERT_TRUE(q.ok());
  ASSERT_TRUE(*q->Next());
  EXPECT_FALSE(q->value(0).IsAcyclic());
  EXPECT_TRUE(q->value(2).IsAcyclic());
  OwnedTerm finite = OwnedTerm::Finite(q->value(0));
  EXPECT_TRUE(finite.ref().IsAcyclic());
  EXPECT_EQ(finite.ToString(), "@(_G0,[_G0=f(_G0,g(_G0))])");
  EXPECT_EQ(OwnedTerm::Finite(q->value(2)).ToString(), "h(1)");
}

}  // namespace
}  // namespace somkb::engine
