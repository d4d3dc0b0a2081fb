// SPDX-License-Identifier: BSD-3-Clause
//
// The solver: unification, cut barriers, exceptions, indexing, deep
// recursion, last-call optimisation, limits, tabling, the database,
// concurrency and foreign predicates.
#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "engine/machine.h"
#include "engine_test_util.h"

namespace somkb::engine {
namespace {

using testing::EngineFixture;

class SolverTest : public EngineFixture {};

TEST_F(SolverTest, UnificationAndOccursCheck) {
  EXPECT_EQ(Once("f(X, b) = f(a, Y)"), "X = a, Y = b");
  EXPECT_EQ(Once("f(X, X) = f(a, b)"), "false");
  EXPECT_EQ(Once("X = Y, Y = 3"), "X = 3, Y = 3");
  EXPECT_EQ(Once("unify_with_occurs_check(X, f(X))"), "false");
  EXPECT_EQ(Once("\\+ \\+ X = f(X)"), "true");  // without the flag, X = f(X) succeeds (no check)
  EXPECT_EQ(Once("f(A, g(A)) \\= f(b, g(c))"), "true");
  Load(":- set_prolog_flag(occurs_check, true).\n");
  EXPECT_EQ(Once("X = f(X)"), "false");
  EXPECT_EQ(Once("f(X, Y) = f(Y, g(X))"), "false");
  EXPECT_EQ(Once("X = f(Y)"), "X = f(Y)");
}

// Clause heads are compiled (Clause::head_ops): arguments read a caller's
// term or build one when the caller's argument is unbound, first occurrences
// need no initialised slot, and a variable first seen inside a nested term is
// handled by the generic unifier. Every shape in both directions, with the
// occurs check off (compiled) and on (generic), must give the same answers.
TEST_F(SolverTest, CompiledHeadsReadAndWriteEveryArgumentShape) {
  Load(R"(
    app([], L, L).
    app([H|T], L, [H|R]) :- app(T, L, R).
    nrev([], []).
    nrev([H|T], R) :- nrev(T, RT), app(RT, [H], R).
    same(f(X, X), X).
    nested(f(g(X), [Y|Z]), X, Y, Z).
    late(f(h(X)), X, X).
    mixed(p(1, a, 2.5, "s", X), X).
    body_only(X, Y) :- Z = X, Y = Z.
    pair(K-V, K, V).
  )");
  for (bool occurs : {false, true}) {
    SCOPED_TRACE(occurs ? "occurs_check true" : "occurs_check false");
    Load(occurs ? ":- set_prolog_flag(occurs_check, true).\n"
                : ":- set_prolog_flag(occurs_check, false).\n");
    EXPECT_EQ(Once("app([1,2], [3], L)"), "L = [1,2,3]");
    EXPECT_EQ(
        All("app(X, Y, [1,2])"),
        (std::vector<std::string>{"X = [], Y = [1,2]", "X = [1], Y = [2]", "X = [1,2], Y = []"}));
    EXPECT_EQ(Once("nrev([1,2,3,4], R)"), "R = [4,3,2,1]");
    EXPECT_EQ(Once("app([A|B], C, [x,y])"), "A = x, B = [], C = [y]");
    EXPECT_EQ(Once("same(f(a, a), X)"), "X = a");
    EXPECT_EQ(Once("same(f(a, b), _)"), "false");
    EXPECT_EQ(Once("same(T, b)"), "T = f(b,b)");
    EXPECT_EQ(Once("same(f(Q, b), a)"), "false");
    EXPECT_EQ(Once("nested(f(g(1), [2,3]), X, Y, Z)"), "X = 1, Y = 2, Z = [3]");
    EXPECT_EQ(Once("nested(T, a, b, [])"), "T = f(g(a),[b])");
    EXPECT_EQ(Once("nested(f(h(1), [2]), _, _, _)"), "false");
    EXPECT_EQ(Once("late(f(h(1)), X, Y)"), "X = 1, Y = 1");
    EXPECT_EQ(Once("late(T, 2, Y)"), "T = f(h(2)), Y = 2");
    EXPECT_EQ(Once("late(f(h(1)), 2, _)"), "false");
    EXPECT_EQ(Once("mixed(p(1, a, 2.5, \"s\", z), X)"), "X = z");
    EXPECT_EQ(Once("mixed(p(1, a, 2.5, \"t\", z), _)"), "false");
    EXPECT_EQ(Once("mixed(P, q)"), "P = p(1,a,2.5,\"s\",q)");
    EXPECT_EQ(Once("body_only(5, Y)"), "Y = 5");
    EXPECT_EQ(Once("pair(P, k, V), V = v"), "P = k-v, V = v");
    EXPECT_EQ(Once("pair(k-v, K, V)"), "K = k, V = v");
  }
  // Only the occurs check rejects a cyclic binding made by a head.
  EXPECT_EQ(Once("same(f(X, g(X)), _)"), "false");
}

// A predicate of a few clauses picks its candidates on the first argument
// and, when that leaves several, on the others too: no choicepoint is left
// when one clause fits.
TEST_F(SolverTest, FewClausesLeaveNoChoicepointWhenOneFits) {
  Load(R"(
    k(a, 1, x).
    k(a, 2, y).
    k(b, 1, z).
    k(X, 3, X).
  )");
  auto det = [&](std::string_view goal) {
    auto q = engine_->StartQuery(goal);
    EXPECT_TRUE(q.ok());
    Result<bool> r = q->Next();
    EXPECT_TRUE(r.ok() && *r) << goal;
    return q->machine()->TEST_ChoicePoints() == 0;
  };
  EXPECT_TRUE(det("k(b, 1, Z)"));  // the first argument leaves two, the second one
  EXPECT_TRUE(det("k(a, 2, Z)"));  // the first leaves three
  EXPECT_FALSE(det("k(b, _, Z)"));
  EXPECT_FALSE(det("k(a, _, Z)"));
  EXPECT_EQ(All("k(a, N, Z)"),
            (std::vector<std::string>{"N = 1, Z = x", "N = 2, Z = y", "N = 3, Z = a"}));
  EXPECT_EQ(All("k(X, 3, Y)"), (std::vector<std::string>{"Y = X"}));
  EXPECT_EQ(All("k(c, N, Z)"), (std::vector<std::string>{"N = 3, Z = c"}));
}

TEST_F(SolverTest, CutBarriers) {
  Load(R"(
    t1(X) :- member(X, [1,2,3]), X > 1, !.
    t2(X) :- call(!), member(X, [1,2]).          % call/1 is opaque to cut
    t3(X) :- ( member(X, [1,2,3]), ! -> true ; X = none ).  % cut local to the condition
    t4(X) :- ( member(X, [1,2,3]) -> true ; true ).
    t5(X) :- member(X, [1,2,3]), ( X >= 2, ! ; fail ).      % cut inside ; cuts the clause
    t6(X) :- \+ \+ X = 1, var(X).
    t7(R) :- findall(X, (member(X, [1,2,3]), X > 1, !), R).
    t8(X) :- ( member(X, [1,2,3]) *-> true ; X = none ).
    t9(X) :- G = (member(X, [a,b]), !), G.
  )");
  EXPECT_EQ(All("t1(X)"), (std::vector<std::string>{"X = 2"}));
  EXPECT_EQ(All("t2(X)"), (std::vector<std::string>{"X = 1", "X = 2"}));
  EXPECT_EQ(All("t3(X)"), (std::vector<std::string>{"X = 1"}));
  EXPECT_EQ(All("t4(X)"), (std::vector<std::string>{"X = 1"}));
  EXPECT_EQ(All("t5(X)"), (std::vector<std::string>{"X = 2"}));
  EXPECT_EQ(Once("t6(X)"), "true");
  EXPECT_EQ(Once("t7(R)"), "R = [2]");
  EXPECT_EQ(All("t8(X)"), (std::vector<std::string>{"X = 1", "X = 2", "X = 3"}));
  EXPECT_EQ(All("t9(X)"), (std::vector<std::string>{"X = a"}));
  EXPECT_EQ(All("member(X, [1,2,3]), !"), (std::vector<std::string>{"X = 1"}));
  EXPECT_EQ(All("(X = 1 ; X = 2), \\+ X = 1"), (std::vector<std::string>{"X = 2"}));
  EXPECT_EQ(All("once(member(X, [a,b]))"), (std::vector<std::string>{"X = a"}));
  EXPECT_EQ(All("forall(member(X, [1,2]), X > 0)"), (std::vector<std::string>{"true"}));
  EXPECT_EQ(Once("forall(member(X, [1,2]), X > 1)"), "false");
}

TEST_F(SolverTest, ExceptionsCarryIsoErrorTerms) {
  EXPECT_EQ(Once("catch(X is foo + 1, error(E, _), true)"), "E = type_error(evaluable,foo/0)");
  EXPECT_EQ(Once("catch(X is Y + 1, error(E, _), true)"), "E = instantiation_error");
  EXPECT_EQ(Once("catch(X is 1 / 0, error(E, _), true)"), "E = evaluation_error(zero_divisor)");
  EXPECT_EQ(Once("catch(X is 1 mod 2.0, error(E, _), true)"), "E = type_error(integer,2.0)");
  EXPECT_EQ(Once("catch(X is 9223372036854775807 + 1, error(E, _), true)"),
            "E = evaluation_error(int_overflow)");
  EXPECT_EQ(Once("catch(undefined_pred_xyz, error(E, _), true)"),
            "E = existence_error(procedure,undefined_pred_xyz/0)");
  EXPECT_EQ(Once("catch(call(1), error(E, _), true)"), "E = type_error(callable,1)");
  EXPECT_EQ(Once("catch(functor(F, foo, -1), error(E, _), true)"),
            "E = domain_error(not_less_than_zero,-1)");
  EXPECT_EQ(Once("catch(arg(x, f(a), _), error(E, _), true)"), "E = type_error(integer,x)");
  EXPECT_EQ(Once("catch(atom_length(X, Y), error(E, _), true)"), "E = instantiation_error");
  EXPECT_EQ(Once("catch(throw(my_ball), B, true)"), "B = my_ball");
  EXPECT_EQ(Once("catch(catch(throw(inner), outer, true), B, true)"), "B = inner");
  EXPECT_EQ(Once("catch((X = 1, throw(f(X))), f(Y), true)"), "Y = 1");
  EXPECT_EQ(Once("catch(throw(a), b, true)"), "error: a");
  // A catch/3 whose goal has exited no longer catches.
  EXPECT_EQ(Once("catch(member(X, [1,2]), _, true), throw(after)"), "error: after");
  // Bindings are undone before the recovery runs.
  EXPECT_EQ(Once("catch((X = 1, throw(e)), e, true)"), "true");
  EXPECT_EQ(Once("catch(X is 1 + a, error(type_error(T, C), context(P, _)), true)"),
            "T = evaluable, C = a/0, P = (is)/2");
  auto q = engine_->StartQuery("throw(error(type_error(integer, abc), context(foo/2, _)))");
  ASSERT_TRUE(q.ok());
  Result<bool> r = q->Next();
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(Engine::DescribeError(q->exception()),
            "foo/2: Type error: `integer' expected, found `abc'");
}

TEST_F(SolverTest, ArithmeticFunctions) {
  EXPECT_EQ(Once("X is 7 / 2"), "X = 3.5");
  EXPECT_EQ(Once("X is 8 / 2"), "X = 4");
  EXPECT_EQ(Once("X is -7 // 2"), "X = -3");
  EXPECT_EQ(Once("X is -7 mod 2"), "X = 1");
  EXPECT_EQ(Once("X is -7 rem 2"), "X = -1");
  EXPECT_EQ(Once("X is -7 div 2"), "X = -4");
  EXPECT_EQ(Once("X is 2 ** 10"), "X = 1024");
  EXPECT_EQ(Once("catch(X is 2 ^ 100, error(E, _), true)"), "E = evaluation_error(int_overflow)");
  EXPECT_EQ(Once("X is max(3, 4.0) + abs(-2) + sign(-5) + min(1, 2)"), "X = 6.0");
  EXPECT_EQ(Once("X is truncate(3.7) + round(2.5) + ceiling(1.1) + floor(-1.1)"), "X = 6");
  EXPECT_EQ(Once("X is 5 >> 1 + (1 << 3) + (6 /\\ 3) + (6 \\/ 1) + (5 xor 1) + \\ 0"), "X = 22");
  EXPECT_EQ(Once("X is gcd(12, 18) + msb(1024)"), "X = 16");
  EXPECT_EQ(Once("X is sqrt(16.0) + exp(0) + log(1) + sin(0) + cos(0) + atan2(0, 1)"), "X = 6.0");
  EXPECT_EQ(Once("catch(X is sqrt(-1), error(E, _), true)"), "E = evaluation_error(undefined)");
  EXPECT_EQ(
      Once("X is float_integer_part(2.5) + float_fractional_part(2.5) + float(1) + integer(2.6)"),
      "X = 6.5");
  EXPECT_EQ(Once("X is cot(1.0) - 1 / tan(1.0)"), "X = 0.0");
  EXPECT_EQ(Once("X is pi - 4 * atan(1)"), "X = 0.0");
  EXPECT_EQ(Once("X is 7 / 7.0, Y is 2.0 ** 3, Z is 2 ** -1"), "X = 1.0, Y = 8.0, Z = 0.5");
  EXPECT_EQ(Once("X = 3, X =:= 3.0, X =\\= 4, X < 4, X >= 3, 2 =< X"), "X = 3");
  EXPECT_NE(Once("X is random(10), X >= 0, X < 10, Y is random_float, Y < 1.0, !").find("X = "),
            std::string::npos);
}

// is/2 and comparisons in clause bodies are evaluated from the clause
// template (no heap term); results and errors must match the built-term path
// (expected values from swipl 9 on the same clauses).
TEST_F(SolverTest, ArithmeticInClauseBodies) {
  Load(R"(
    ar(X, Y) :- Y is X * 2 + 1.
    ar_err(E) :- catch(_ is foo + 1, error(E, _), true).
    ar_inst(E) :- catch(_ is _ + 1, error(E, _), true).
    ar_ctx(E) :- catch(_ is 1 / 0, error(E, context(_, _)), true).
    ar_cmp_err(E) :- catch(a < 1, error(E, _), true).
    ar_bt(Y) :- member(X, [1,2,3]), Y is X * 10, Y > 15.
    cmp(X) :- X =:= 3.0, X =\= 4, X < 4, X > 2, X =< 3, X >= 3, \+ X > 3, \+ X < 3.
    ar_ops(L) :- A is 7 mod -2, B is -7 // 2, C is 5 >> 1, D is 6 /\ 3, E is 6 \/ 1,
                 F is -7 mod 2, G is 1.5 + 1, H is 2 ** 3, I is -8 >> 1, J is 7 // -1,
                 K is 9 mod -1, L = [A,B,C,D,E,F,G,H,I,J,K].
    ar_fixed :- 3 is 1 + 2, \+ 4 is 1 + 2, 3.0 is 1.5 * 2, \+ a is 1, \+ f(_) is 1.
    ar_other(L) :- A is "a" + 0, B is [5] + 1, E = 1 + 2, C is E * 2,
                   D is max(3, 4.0) - abs(-2), F is pi - pi, L = [A,B,C,D,F].
    ar_over(E) :- catch(_ is 9223372036854775807 + 1, error(E, _), true).
    ar_zero(E) :- catch(_ is 1 mod 0, error(E, _), true).
    ar_type(E) :- catch(_ is 1 >> 1.0, error(E, _), true).
    ar_unbound_cmp(E) :- catch(_ < 1, error(E, _), true).
    ar_deep(K, N) :- mk(K, T), N is T.
    mk(0, 0) :- !.
    mk(K, T + 1) :- K1 is K - 1, mk(K1, T).
  )");
  EXPECT_EQ(Once("ar(5, Y)"), "Y = 11");
  EXPECT_EQ(Once("ar_err(E)"), "E = type_error(evaluable,foo/0)");
  EXPECT_EQ(Once("ar_inst(E)"), "E = instantiation_error");
  EXPECT_EQ(Once("ar_ctx(E)"), "E = evaluation_error(zero_divisor)");
  EXPECT_EQ(Once("ar_cmp_err(E)"), "E = type_error(evaluable,a/0)");
  // Backtracking into member/2 re-runs `Y is X * 10` with Y unbound again.
  EXPECT_EQ(All("ar_bt(Y)"), (std::vector<std::string>{"Y = 20", "Y = 30"}));
  EXPECT_EQ(Once("cmp(3)"), "true");
  EXPECT_EQ(Once("ar_ops(L)"), "L = [-1,-3,2,2,7,1,2.5,8,-4,-7,0]");
  EXPECT_EQ(Once("ar_fixed"), "true");
  EXPECT_EQ(Once("ar_other(L)"), "L = [97,6,6,2.0,0.0]");
  EXPECT_EQ(Once("ar_over(E)"), "E = evaluation_error(int_overflow)");
  EXPECT_EQ(Once("ar_zero(E)"), "E = evaluation_error(zero_divisor)");
  EXPECT_EQ(Once("ar_type(E)"), "E = type_error(integer,1.0)");
  EXPECT_EQ(Once("ar_unbound_cmp(E)"), "E = instantiation_error");
  EXPECT_EQ(Once("ar_deep(5000, N)"), "N = 5000");
  // A very deep expression is a resource error, not a C++ stack overflow.
  EXPECT_EQ(Once("catch(ar_deep(200000, _), error(resource_error(R), _), true)"), "R = memory");
  EXPECT_EQ(Once("ar(1, Y)"), "Y = 3");
}

TEST_F(SolverTest, IndexingOnFirstAndOtherArguments) {
  Load(R"(
    color(red, 1). color(green, 2). color(X, 0) :- X = any. color(blue, 3).
    color(f(1), 4). color(f(2), 5). color(1.5, 6). color(7, 7). color(red, 8).
  )");
  EXPECT_EQ(All("color(red, N)"), (std::vector<std::string>{"N = 1", "N = 8"}));
  EXPECT_EQ(All("color(f(_), N)"), (std::vector<std::string>{"N = 4", "N = 5"}));
  EXPECT_EQ(All("color(7, N)"), (std::vector<std::string>{"N = 7"}));
  EXPECT_EQ(All("color(C, 3)"), (std::vector<std::string>{"C = blue"}));
  EXPECT_EQ(All("color(1.5, N)"), (std::vector<std::string>{"N = 6"}));
  EXPECT_EQ(All("color(any, N)"), (std::vector<std::string>{"N = 0"}));
  EXPECT_EQ(All("color(C, 0)"), (std::vector<std::string>{"C = any"}));
  // A large asserted table: lookups by the first and by the second argument.
  EXPECT_EQ(Once("forall(between(1, 200000, I), (J is I mod 1000, assertz(edge(I, J))))"), "true");
  EXPECT_EQ(Once("edge(123456, J)"), "J = 456");
  EXPECT_EQ(Once("aggregate_all(count, edge(_, 999), N)"), "N = 200");
  EXPECT_EQ(Once("aggregate_all(count, edge(_, 5), N)"), "N = 200");
  // Lookup by first argument leaves no choicepoint.
  auto q = engine_->StartQuery("edge(777, J)");
  ASSERT_TRUE(q.ok());
  ASSERT_TRUE(q->Next().value());
  EXPECT_EQ(q->machine()->TEST_ChoicePoints(), 0u);
  // Assert after the index was built: new clauses are found.
  EXPECT_EQ(Once("assertz(edge(300000, 999)), aggregate_all(count, edge(_, 999), N)"), "N = 201");
  EXPECT_EQ(Once("retract(edge(300000, 999)), aggregate_all(count, edge(_, 999), N)"), "N = 200");
}

// Index lists keep clause order with variable-key clauses mixed in, keys not
// in the table fall back to the variable-key clauses, and a call picks the
// more selective bound argument when the first one matches many clauses.
TEST_F(SolverTest, IndexesKeepClauseOrderAndPickTheSelectiveArgument) {
  EXPECT_EQ(
      Once(
          "forall(between(1, 50, I), (J is I mod 3, assertz(big(I, J)))), assertz(big(_, mid)), "
          "forall(between(51, 100, I), (J is I mod 3, assertz(big(I, J)))), assertz(big(_, last))"),
      "true");
  EXPECT_EQ(Once("findall(J, big(7, J), L)"), "L = [1,mid,last]");
  EXPECT_EQ(Once("findall(J, big(70, J), L)"), "L = [mid,1,last]");
  EXPECT_EQ(Once("findall(J, big(999, J), L)"), "L = [mid,last]");
  EXPECT_NE(Once("findall(I, big(I, 2), L), length(L, N), L = [F|_], last(L, X)")
                .find("N = 33, F = 2, X = 98"),
            std::string::npos);
  EXPECT_EQ(Once("\\+ \\+ (findall(I, big(I, last), L), L = [V], var(V))"), "true");
  EXPECT_EQ(Once("forall(between(1, 1000, I), assertz(sel(a, I))), forall(between(1, 20, I), "
                 "assertz(sel(b, I)))"),
            "true");
  EXPECT_EQ(Once("aggregate_all(count, sel(a, _), N)"), "N = 1000");
  EXPECT_EQ(Once("findall(X, sel(X, 7), L)"), "L = [a,b]");
  // sel(a, 500): the first argument matches 1000 clauses, the second one
  // (the call takes the second argument's list); no choicepoint is left.
  auto q = engine_->StartQuery("sel(a, 500)");
  ASSERT_TRUE(q.ok());
  ASSERT_TRUE(q->Next().value());
  EXPECT_EQ(q->machine()->TEST_ChoicePoints(), 0u);
  // Consulted (static) tables are indexed the same way.
  std::string text;
  for (int i = 1; i <= 3000; ++i)
    text += "st(" + std::to_string(i) + ", k" + std::to_string(i % 7) + ").\n";
  Load(text);
  EXPECT_EQ(Once("st(2999, K)"), "K = k3");
  EXPECT_EQ(Once("aggregate_all(count, st(_, k3), N)"), "N = 429");
}

TEST_F(SolverTest, MillionDeepRecursionCompletes) {
  Load(
      "len([], 0).\nlen([_|T], N) :- len(T, N0), N is N0 + 1.\n"
      "mk(0, []) :- !.\nmk(N, [N|T]) :- N1 is N - 1, mk(N1, T).\n");
  EXPECT_EQ(Once("\\+ \\+ (mk(1000000, L), len(L, N), N == 1000000)"), "true");
  EXPECT_EQ(Once("numlist(1, 1000000, L), length(L, N), last(L, X), msort(L, S), length(S, M)")
                .find("error"),
            std::string::npos);
}

// Queries on one thread reuse the previous query's heap, trail and findall
// buffers (machine.cc, BufferCache / spare_collector_): a reused buffer must
// start empty, so later queries see none of the earlier query's data.
TEST_F(SolverTest, ReusedBuffersStartEmptyInTheNextQuery) {
  Load(
      ":- table reach/2.\nreach(X, Y) :- reach(X, Z), e(Z, Y).\nreach(X, Y) :- e(X, Y).\n"
      "e(1, 2). e(2, 3). e(3, 1). e(3, 4).\n");
  for (int round = 0; round < 3; ++round) {
    EXPECT_EQ(Once("findall(X-_, between(1, 200000, X), _L), length(_L, N), last(_L, Z-_)"),
              "N = 200000, Z = 200000")
        << round;
    EXPECT_EQ(Once("findall(X, member(X, [a, b]), L)"), "L = [a,b]") << round;
    EXPECT_EQ(Once("findall(Y, reach(1, Y), _L), msort(_L, S)"), "S = [1,2,3,4]") << round;
    auto q = engine_->StartQuery("X = f(Y)");
    ASSERT_TRUE(q.ok());
    ASSERT_TRUE(q->Next().value());
    EXPECT_LT(q->machine()->TEST_HeapSize(), 64u) << round;
  }
}

TEST_F(SolverTest, TailRecursiveLoopRunsInConstantMemory) {
  Load(
      "loop(0) :- !.\nloop(N) :- N1 is N - 1, loop(N1).\n"
      "count(N, N) :- !.\ncount(I, N) :- I1 is I + 1, count(I1, N).\n");
  auto q = engine_->StartQuery("loop(10000000)");
  ASSERT_TRUE(q.ok());
  ASSERT_TRUE(q->Next().value());
  internal::Machine* m = q->machine();
  EXPECT_GT(m->TEST_GcRuns(), 0u);
  EXPECT_LT(m->TEST_HeapSize() * sizeof(internal::Cell), size_t{64} << 20);
  QueryOptions small;
  small.limits.max_memory_bytes = size_t{48}
                                  << 20;  // far less than 10M iterations would need without LCO/GC
  EXPECT_EQ(Once("count(0, 10000000)", std::move(small)), "true");
}

TEST_F(SolverTest, GrowingLiveDataHitsTheMemoryBudgetWithoutThrashingTheCollector) {
  // Live data growing towards the budget must end in resource_error(memory)
  // after a bounded number of collections, not one collection every few
  // thousand inferences until the time limit (the collector keeps a quarter
  // of the budget as headroom).
  QueryOptions mem;
  mem.limits.max_memory_bytes = size_t{64} << 20;
  auto q = engine_->StartQuery("numlist(1, 100000000, L)", std::move(mem));
  ASSERT_TRUE(q.ok());
  Result<bool> r = q->Next();
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kResourceExhausted) << r.status();
  EXPECT_NE(q->exception().ToString().find("resource_error(memory)"), std::string::npos);
  // 10 collections with the headroom rule, 28 (and growing with the budget) without it.
  EXPECT_LT(q->machine()->TEST_GcRuns(), 20u);
  EXPECT_EQ(Once("X is 1 + 1"), "X = 2");
}

TEST_F(SolverTest, LimitsRaiseResourceErrorsAndTheEngineStaysUsable) {
  Load(
      "spin :- spin.\ngrow(X) :- grow(Y), X is Y + 1.\n"
      "loop(0) :- !.\nloop(N) :- N1 is N - 1, loop(N1).\n");
  QueryOptions inf;
  inf.limits.max_inferences = 100000;
  auto q = engine_->StartQuery("spin", std::move(inf));
  ASSERT_TRUE(q.ok());
  Result<bool> r = q->Next();
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kResourceExhausted);
  EXPECT_NE(q->exception().ToString().find("resource_error(inferences)"), std::string::npos);

  QueryOptions time;
  time.limits.timeout = std::chrono::milliseconds(100);
  auto t = engine_->StartQuery("spin", std::move(time));
  ASSERT_TRUE(t.ok());
  r = t->Next();
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kDeadlineExceeded);

  QueryOptions mem;
  mem.limits.max_memory_bytes = size_t{32} << 20;
  auto g = engine_->StartQuery("grow(X)", std::move(mem));
  ASSERT_TRUE(g.ok());
  r = g->Next();
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kResourceExhausted);
  EXPECT_NE(g->exception().ToString().find("resource_error(memory)"), std::string::npos);

  std::atomic<bool> cancel{false};
  QueryOptions cq;
  cq.limits.cancel = &cancel;
  auto c = engine_->StartQuery("spin", std::move(cq));
  ASSERT_TRUE(c.ok());
  std::thread canceller([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    cancel = true;
  });
  r = c->Next();
  canceller.join();
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kCancelled);

  // Catchable inside the goal.
  QueryOptions inf2;
  inf2.limits.max_inferences = 50000;
  EXPECT_EQ(Once("catch(spin, error(resource_error(R), _), true)", std::move(inf2)),
            "R = inferences");
  // And the engine is fine afterwards.
  EXPECT_EQ(Once("loop(100000), X = done"), "X = done");
}

TEST_F(SolverTest, TablingTerminatesOnCyclicGraphs) {
  Load(R"(
    :- table path/2.
    edge(a, b). edge(b, c). edge(c, a). edge(c, d).
    path(X, Y) :- path(X, Z), edge(Z, Y).
    path(X, Y) :- edge(X, Y).
    :- table rpath/2.
    rpath(X, Y) :- edge(X, Y).
    rpath(X, Y) :- edge(X, Z), rpath(Z, Y).
    :- table sg/2.
    par(c1, p1). par(c2, p1). par(p1, g). par(p2, g).
    sg(X, X) :- par(X, _).
    sg(X, Y) :- par(X, XP), sg(XP, YP), par(Y, YP).
  )");
  auto sorted = [&](const std::string& goal) {
    return Once("findall(Y, " + goal + ", L), msort(L, S), length(L, N)");
  };
  EXPECT_NE(sorted("path(a, Y)").find("S = [a,b,c,d], N = 4"), std::string::npos)
      << sorted("path(a, Y)");
  EXPECT_NE(sorted("rpath(a, Y)").find("S = [a,b,c,d], N = 4"), std::string::npos)
      << sorted("rpath(a, Y)");
  EXPECT_NE(sorted("path(d, Y)").find("S = [], N = 0"), std::string::npos);
  EXPECT_NE(Once("findall(X-Y, path(X, Y), L), length(L, N)").find("N = 12"), std::string::npos);
  EXPECT_NE(sorted("sg(c1, Y)").find("S = [c1,c2], N = 2"), std::string::npos)
      << sorted("sg(c1, Y)");
}

TEST_F(SolverTest, DatabaseLogicalUpdateView) {
  Load(":- dynamic counter/1, item/1.\ncounter(0).\nitem(1). item(2).\nstatic_fact(1).\n");
  EXPECT_EQ(Once("forall(item(X), (Y is X + 10, assertz(item(Y)))), findall(X, item(X), L)"),
            "L = [1,2,11,12]");
  EXPECT_EQ(Once("retract(counter(C)), C1 is C + 1, assertz(counter(C1)), counter(V)"),
            "C = 0, C1 = 1, V = 1");
  EXPECT_EQ(All("retract(item(X))"),
            (std::vector<std::string>{"X = 1", "X = 2", "X = 11", "X = 12"}));
  EXPECT_EQ(Once("item(_)"), "false");
  EXPECT_EQ(Once("asserta(item(b)), asserta(item(a)), findall(X, item(X), L)"), "L = [a,b]");
  EXPECT_EQ(Once("retractall(item(_)), findall(X, item(X), L)"), "L = []");
  EXPECT_EQ(Once("catch(assertz(static_fact(2)), error(E, _), true)"),
            "E = permission_error(modify,static_procedure,static_fact/1)");
  EXPECT_EQ(Once("catch(assertz((foo :- 1)), error(E, _), true)"), "E = type_error(callable,1)");
  EXPECT_EQ(Once("assertz((r(X) :- X > 1, !)), clause(r(A), B)"), "B = (A>1,!)");
  EXPECT_EQ(Once("abolish(r/1), catch(r(1), error(E, _), true)"),
            "E = existence_error(procedure,r/1)");
  EXPECT_EQ(Once("asserta((bar(X) :- X)), clause(bar(Y), B)"), "B = call(Y)");
  EXPECT_EQ(Once("catch(set_prolog_flag(date, x), error(E, _), true)"),
            "E = domain_error(prolog_flag,date)");
  // A running call does not see clauses retracted after it started.
  Load(":- dynamic q/1.\nq(1). q(2). q(3).\n");
  EXPECT_EQ(Once("findall(X, (q(X), retractall(q(_))), L)"), "L = [1,2,3]");
}

TEST_F(SolverTest, TermInspectionAndGlobals) {
  EXPECT_EQ(Once("functor(f(a, b), N, A)"), "N = f, A = 2");
  EXPECT_EQ(Once("functor(T, g, 2), T = g(x, y)"), "T = g(x,y)");
  EXPECT_EQ(All("arg(N, f(a, b), X)"), (std::vector<std::string>{"N = 1, X = a", "N = 2, X = b"}));
  EXPECT_EQ(Once("f(a, b) =.. L"), "L = [f,a,b]");
  EXPECT_EQ(Once("T =.. [g, 1]"), "T = g(1)");
  EXPECT_EQ(Once("copy_term(f(X, Y, X), f(a, B, C))"), "C = a");
  EXPECT_NE(Once("copy_term(f(X, Y, X), Z), Z = f(P, Q, R), (P == R, P \\== X -> W = yes ; W = no)")
                .find("W = yes"),
            std::string::npos);
  EXPECT_NE(
      Once("term_variables(f(X, g(Y, X)), L), (L == [X, Y] -> R = yes ; R = no), length(L, N)")
          .find("R = yes, N = 2"),
      std::string::npos);
  EXPECT_EQ(Once("T = f(a), (setarg(1, T, b), fail ; true)"), "T = f(a)");
  EXPECT_EQ(Once("T = f(a), setarg(1, T, b)"), "T = f(b)");
  EXPECT_EQ(Once("nb_setval(k, f(1)), nb_getval(k, V)"), "V = f(1)");
  EXPECT_EQ(Once("nb_getval(k, V)"), "V = f(1)");
  EXPECT_EQ(Once("b_setval(v, 1), b_getval(v, X)"), "X = 1");
  EXPECT_EQ(Once("compare(O, 1, a)"), "O = (<)");
  EXPECT_EQ(Once("compare(O, f(b), f(a))"), "O = (>)");
  EXPECT_EQ(Once("X = 1.0, Y = 1, compare(O, X, Y)"), "X = 1.0, Y = 1, O = (<)");
  EXPECT_EQ(Once("succ(X, 4), plus(2, Y, 7)"), "X = 3, Y = 5");
  EXPECT_EQ(All("between(1, 3, X)"), (std::vector<std::string>{"X = 1", "X = 2", "X = 3"}));
  EXPECT_EQ(Once("length(L, 2), L = [a, b]"), "L = [a,b]");
  EXPECT_NE(Once("length(L, N), N >= 2, !").find("N = 2"), std::string::npos);
  EXPECT_EQ(Once("length([a, b, c], N)"), "N = 3");
  EXPECT_EQ(Once("findall(X-Y, member(X-Y, [1-a, 2-b]), L, [end])"), "L = [1-a,2-b,end]");
  EXPECT_EQ(Once("statistics(inferences, I), integer(I)").substr(0, 4), "I = ");
}

TEST_F(SolverTest, ReflectionOutputCaptureAndUnknownFlag) {
  Load(":- dynamic d/1.\nd(1).\nsp(a). sp(b).\n");
  EXPECT_EQ(Once("with_output_to(string(S), (write(a), print(f('B'))))"), "S = \"af('B')\"");
  EXPECT_EQ(Once("with_output_to(atom(A), forall(member(X, [1,2]), write(X)))"), "A = '12'");
  EXPECT_EQ(Once("with_output_to(codes(C), write(hi))"), "C = [104,105]");
  EXPECT_EQ(Once("catch(with_output_to(atom(_), throw(x)), x, true)"), "true");
  EXPECT_EQ(Once("current_predicate(sp/N)"), "N = 1");
  EXPECT_EQ(Once("current_predicate(nope/_)"), "false");
  EXPECT_EQ(
      Once("predicate_property(d(_), dynamic), predicate_property(sp(_), number_of_clauses(N))"),
      "N = 2");
  EXPECT_EQ(Once("predicate_property(atom(_), built_in)"), "true");
  EXPECT_EQ(Once("catch(call((fail, 1)), error(E, _), true)"), "E = type_error(callable,(fail,1))");
  EXPECT_EQ(Once("catch(\\+ 3, error(E, _), true)"), "E = type_error(callable,3)");
  EXPECT_EQ(Once("catch(findall(X, (true ; 4), _), error(E, _), true)"),
            "E = type_error(callable,(true;4))");
  EXPECT_EQ(
      Once("set_prolog_flag(unknown, fail), \\+ no_such_pred, set_prolog_flag(unknown, error)"),
      "true");
  EXPECT_EQ(Once("current_prolog_flag(unknown, F)"), "F = error");
}

TEST_F(SolverTest, ForeignPredicatesDetAndNondet) {
  engine_->RegisterDet("twice", 2, [](CallContext& c) {
    TermRef a = c.Arg(0);
    if (a.IsVar()) c.ThrowInstantiationError();
    if (!a.IsInt()) c.ThrowTypeError("integer", a);
    return c.UnifyArg(1, c.MakeInt(a.IntValue() * 2));
  });
  engine_->RegisterNondet("upto", 2, [](CallContext& c) {
    int64_t hi = c.Arg(0).IntValue();
    if (c.first_call()) c.redo_state() = int64_t{1};
    int64_t i = std::any_cast<int64_t>(c.redo_state());
    c.redo_state() = i + 1;
    if (i > hi) return Outcome::kFail;
    if (!c.UnifyArg(1, c.MakeInt(i))) return i == hi ? Outcome::kFail : Outcome::kNext;
    return i == hi ? Outcome::kTrue : Outcome::kRetry;
  });
  engine_->RegisterDet("ctx", 1, [](CallContext& c) {
    const int* v = std::any_cast<const int*>(c.user_context());
    TermRef items[] = {c.MakeAtom("v"), c.MakeInt(*v), c.MakeString("s")};
    return c.UnifyArg(0, c.MakeCompound("k", items));
  });
  EXPECT_EQ(Once("twice(21, X)"), "X = 42");
  EXPECT_NE(Once("catch(twice(a, _), error(E, C), true)").find("C = context(twice/2,"),
            std::string::npos);
  EXPECT_EQ(All("upto(3, X)"), (std::vector<std::string>{"X = 1", "X = 2", "X = 3"}));
  EXPECT_EQ(All("upto(5, 4)"), (std::vector<std::string>{"true"}));
  EXPECT_EQ(Once("upto(3, X), X > 1, !"), "X = 2");
  int value = 7;
  QueryOptions o;
  o.user_context = static_cast<const int*>(&value);
  EXPECT_EQ(Once("ctx(K)", std::move(o)), "K = k(v,7,\"s\")");
  // A goal given as a term, and pre-bound variables.
  auto q = engine_->StartQuery(OwnedTerm::Compound("twice", {OwnedTerm::Int(5), OwnedTerm::Var()}));
  ASSERT_TRUE(q.ok());
  ASSERT_TRUE(q->Next().value());
  EXPECT_EQ(q->value(0).IntValue(), 10);
  QueryOptions b;
  b.bindings = {{"T", OwnedTerm::Float(1.5)}};
  EXPECT_EQ(Once("X is T * 2", std::move(b)), "X = 3.0, T = 1.5");
}

TEST_F(SolverTest, ConcurrentQueriesShareOneProgram) {
  Load(R"(
    :- dynamic fact/2.
    app([], L, L).
    app([H|T], L, [H|R]) :- app(T, L, R).
    nrev([], []).
    nrev([H|T], R) :- nrev(T, RT), app(RT, [H], R).
    work(Id, N, Len) :- numlist(1, 30, L), nrev_loop(N, L), assertz(fact(Id, N)),
        findall(X, fact(Id, X), Xs), length(Xs, Len).
    nrev_loop(0, _) :- !.
    nrev_loop(N, L) :- nrev(L, _), N1 is N - 1, nrev_loop(N1, L).
  )");
  std::vector<std::thread> threads;
  std::atomic<int> ok{0};
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      for (int i = 1; i <= 20; ++i) {
        QueryOptions o;
        std::ostringstream sink;
        o.output = &sink;
        auto q = engine_->StartQuery(
            "work(" + std::to_string(t) + ", " + std::to_string(i) + ", Len)", std::move(o));
        if (!q.ok()) return;
        Result<bool> r = q->Next();
        if (r.ok() && *r && q->value("Len").IntValue() == i) ok++;
      }
    });
  }
  for (auto& th : threads) th.join();
  EXPECT_EQ(ok.load(), 80);
  EXPECT_EQ(Once("aggregate_all(count, fact(_, _), N)"), "N = 80");
}

}  // namespace
}  // namespace somkb::engine
