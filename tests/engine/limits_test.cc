// SPDX-License-Identifier: BSD-3-Clause
//
// Limits inside long builtins (issue 13 item 2): one call of sort, format,
// atom building, write, assert or tabling can run for seconds without an
// inference, so the wall-time, cancel and memory budgets are polled from
// inside them; the memory budget also counts what a query adds to the
// shared program (clauses, atoms) and what it holds outside the heap
// (findall and table stores, output captures, texts being built).
//
// Each case runs a goal that would run (or grow) far past its limit and
// checks the resource error it gets and how long it took. The figure the
// issue asks for (within 100 ms of the limit) is printed; the assertion
// leaves slack for a loaded machine and the sanitizer build.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <thread>

#include "engine_test_util.h"

namespace somkb::engine {
namespace {

using testing::EngineFixture;

struct LimitCase {
  const char* name;
  const char* goal;
  const char* error;  // the resource_error(...) expected
  int timeout_ms = 0;
  size_t memory_mb = 0;
  uint64_t inferences = 0;
};

// The generous bound of the assertions: limit + this (figures printed are the real overshoot).
constexpr int kSlackMs = 1500;

class LimitsTest : public EngineFixture {
 protected:
  void SetUp() override {
    EngineFixture::SetUp();
    Load(R"(
      cmp(O, A, B) :- compare(O, A, B).
      % f(f(...f(a, a)...)) with both arguments shared: 2^N nodes written out.
      shared(0, T, T).
      shared(N, T0, T) :- N > 0, N1 is N - 1, shared(N1, f(T0, T0), T).
      :- table nat/1.
      nat(0).
      nat(N) :- nat(M), N is M + 1.
      :- dynamic big/2.
      % Right recursion over a 20,000-step chain: one table per suffix.
      :- table chain/1.
      chain(X) :- link(X, _).
      chain(X) :- link(X, Y), chain(Y).
      link(N, M) :- between(1, 20000, N), M is N + 1.
    )");
  }

  // Runs the case; returns the elapsed milliseconds.
  int64_t Run(const LimitCase& k) {
    QueryOptions o;
    if (k.timeout_ms > 0) o.limits.timeout = std::chrono::milliseconds(k.timeout_ms);
    if (k.memory_mb > 0) o.limits.max_memory_bytes = k.memory_mb << 20;
    o.limits.max_inferences = k.inferences;
    const auto t0 = std::chrono::steady_clock::now();
    const std::string answer = Once(k.goal, std::move(o));
    const int64_t ms =
        std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now() - t0)
            .count();
    EXPECT_NE(answer.find(std::string("resource_error(") + k.error + ")"), std::string::npos)
        << k.name << ": " << answer;
    if (k.timeout_ms > 0 && std::string(k.error) == "time") {
      std::printf("[ limit ] %-28s limit %4d ms, stopped after %5lld ms (over by %lld ms)\n",
                  k.name, k.timeout_ms, static_cast<long long>(ms),
                  static_cast<long long>(ms - k.timeout_ms));
    } else {
      std::printf("[ limit ] %-28s %s error after %lld ms\n", k.name, k.error,
                  static_cast<long long>(ms));
    }
    return ms;
  }
};

// Without polls inside these builtins each goal ran thousands of calls (a
// sort, a write of a long list, ...) between two checks: seconds to minutes.
TEST_F(LimitsTest, TimeLimitHoldsInsideLongBuiltins) {
  const LimitCase cases[] = {
      {"msort of integers",
       "numlist(1, 300000, L0), reverse(L0, L), between(1, inf, _), "
       "msort(L, _), fail",
       "time", 300},
      {"msort of compounds",
       "findall(f(X), between(1, 100000, X), L0), reverse(L0, L), "
       "between(1, inf, _), msort(L, _), fail",
       "time", 300},
      {"sort/4 descending",
       "findall(k(X, Y), (between(1, 60000, X), Y is -X), L), "
       "between(1, inf, _), sort(2, @>=, L, _), fail",
       "time", 300},
      {"sort/2", "findall(g(X), between(1, 100000, X), L), between(1, inf, _), sort(L, _), fail",
       "time", 300},
      {"keysort",
       "findall(X-a, between(1, 100000, X), L0), reverse(L0, L), between(1, inf, _), "
       "keysort(L, _), fail",
       "time", 300},
      {"predsort", "numlist(1, 3000, L), between(1, inf, _), predsort(cmp, L, _), fail", "time",
       300},
      {"findall without end", "findall(X, between(1, inf, X), _)", "time", 300},
      {"setof without end", "setof(X, between(1, inf, X), _)", "time", 300},
      {"aggregate_all count", "aggregate_all(count, between(1, inf, _), _)", "time", 300},
      {"atom_codes of a long atom",
       "length(L, 1000000), maplist(=(0'a), L), atom_codes(A, L), "
       "between(1, inf, _), atom_codes(A, _), fail",
       "time", 300},
      {"atomic_list_concat",
       "length(L, 200000), maplist(=(abc), L), between(1, inf, _), "
       "atomic_list_concat(L, ',', _), fail",
       "time", 300},
      {"format with huge widths",
       "between(1, inf, _), format(atom(_), '~*c~t~999999|', "
       "[999999, 0'x]), fail",
       "time", 300},
      {"sub_atom enumeration",
       "length(L, 2000), maplist(=(0'a), L), atom_codes(A, L), "
       "sub_atom(A, _, _, _, S), S == b",
       "time", 300},
      {"sub_atom search",
       "length(L, 300000), maplist(=(0'a), L), atom_codes(A, L), "
       "between(1, inf, _), sub_atom(A, _, _, _, b), fail",
       "time", 300},
      {"write of a long list",
       "numlist(1, 300000, L), between(1, inf, _), "
       "with_output_to(string(_), write(L)), fail",
       "time", 300},
      {"print of a shared term", "shared(40, a, T), with_output_to(string(_), print(T))", "time",
       300},
      {"assert of huge clauses",
       "numlist(1, 200000, L), between(1, inf, I), assertz(big(I, L)), "
       "retract(big(I, _)), fail",
       "time", 300},
      {"tabling without end", "nat(_), fail", "time", 300},
      {"between loop", "between(1, inf, _), fail", "time", 300},
      {"length enumeration", "length(L, N), N > 100000000", "time", 300},
      {"copy_term of a long list",
       "numlist(1, 300000, L), between(1, inf, _), "
       "copy_term(L-_, _), fail",
       "time", 300},
      {"term_to_atom of a long list",
       "numlist(1, 200000, L), between(1, inf, _), "
       "term_to_atom(L, _), fail",
       "time", 300},
  };
  for (const LimitCase& k : cases) {
    SCOPED_TRACE(k.name);
    const int64_t ms = Run(k);
    EXPECT_LT(ms, k.timeout_ms + kSlackMs) << k.name;
  }
}

// Builtins that build a million-element result inside one call (issue 13:
// atom_codes of a 1M-char atom ran 262 ms past a 300 ms limit, tabling
// 142 ms): the list building itself polls, and so does the check before a
// garbage collection. Long texts come from one format/2 call (polled).
TEST_F(LimitsTest, TimeLimitHoldsWhileBuildingLongResults) {
  const LimitCase cases[] = {
      {"atom_codes of a 1M atom",
       "format(atom(A), '~*c', [1000000, 0'a]), between(1, inf, _), atom_codes(A, _), fail", "time",
       300},
      {"atom_chars of a 1M atom",
       "format(atom(A), '~*c', [1000000, 0'a]), between(1, inf, _), atom_chars(A, _), fail", "time",
       300},
      {"string_codes of a 1M string",
       "format(string(S), '~*c', [1000000, 0'a]), between(1, inf, _), string_codes(S, _), fail",
       "time", 300},
      {"string_chars of a 1M string",
       "format(string(S), '~*c', [1000000, 0'a]), between(1, inf, _), string_chars(S, _), fail",
       "time", 300},
      {"atom_codes from a 1M list",
       "format(atom(A), '~*c', [1000000, 0'a]), atom_codes(A, L), between(1, inf, _), "
       "atom_codes(_, L), fail",
       "time", 300},
      {"atom_chars from a 1M list",
       "format(atom(A), '~*c', [1000000, 0'a]), atom_chars(A, L), between(1, inf, _), "
       "atom_chars(_, L), fail",
       "time", 300},
      {"atom_string of a 1M atom",
       "format(atom(A), '~*c', [1000000, 0'a]), between(1, inf, _), atom_string(A, S), "
       "string_length(S, _), fail",
       "time", 300},
      {"atom_concat of 1M atoms",
       "format(atom(A), '~*c', [1000000, 0'a]), between(1, inf, _), atom_concat(A, A, B), "
       "atom_length(B, _), fail",
       "time", 300},
      {"upcase_atom of a 1M atom",
       "format(atom(A), '~*c', [1000000, 0'a]), between(1, inf, _), upcase_atom(A, _), fail",
       "time", 300},
      {"split_string of a 1M string",
       "length(L, 200000), maplist(=(\"ab\"), L), atomic_list_concat(L, ',', A), "
       "between(1, inf, _), split_string(A, \",\", \"\", _), fail",
       "time", 300},
      {"atomic_list_concat split",
       "length(L, 200000), maplist(=(ab), L), atomic_list_concat(L, ',', A), "
       "between(1, inf, _), atomic_list_concat(_, ',', A), fail",
       "time", 300},
      {"length of a 1M list", "between(1, inf, _), length(_, 1000000), fail", "time", 300},
      {"numlist of 1M", "between(1, inf, _), numlist(1, 1000000, _), fail", "time", 300},
      {"term_to_atom reading a long list",
       "numlist(1, 100000, L), term_to_atom(L, A), between(1, inf, _), "
       "term_to_atom(_, A), fail",
       "time", 300},
      {"tabling of a long chain", "between(1, inf, _), chain(_), fail", "time", 300},
      {"tabling, then all answers", "nat(N), N > 100000000", "time", 300},
  };
  for (const LimitCase& k : cases) {
    SCOPED_TRACE(k.name);
    const int64_t ms = Run(k);
    EXPECT_LT(ms, k.timeout_ms + kSlackMs) << k.name;
  }
}

// What a stopped query leaves costs time too (issue 13: "tabling without
// end" 131-157 ms over its limit, the atom_codes of a 1M atom 185-268 ms):
//  - the table of a query stopped while tabling: its answers' variant keys
//    were a node each in a hash map, freed one by one when the query went
//    (100-400 ms for the answers of a second); now one arena per table;
//  - the error term of a limit was built on the heap: at its capacity, a
//    heap of hundreds of MB was copied to a fresh one (and faulted in) for a
//    few cells.
TEST_F(LimitsTest, AQueryStoppedByItsLimitIsFreedAtOnce) {
  {
    std::ostringstream out;
    QueryOptions o;
    o.output = &out;
    o.limits.timeout = std::chrono::milliseconds(1000);
    auto q = engine_->StartQuery("nat(_), fail", std::move(o));
    ASSERT_TRUE(q.ok()) << q.status();
    EXPECT_FALSE(q->Next().ok());
    EXPECT_NE(q->exception().ToString().find("resource_error(time)"), std::string::npos)
        << q->exception().ToString();
    std::optional<Query> query(std::move(q).value());
    const auto t0 = std::chrono::steady_clock::now();
    query.reset();
    const int64_t ms =
        std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now() - t0)
            .count();
    std::printf("[ limit ] freeing the table of a stopped query: %lld ms\n",
                static_cast<long long>(ms));
    EXPECT_LT(ms, 100);
  }
}

// A brand-new thread has no heap cached from an earlier query and has not
// touched the memory its first long result is built in (issue 13: a fresh
// thread's atom_codes of a 1M atom stopped 40-158 ms past its limit; the
// heap's growth wrote every new cell once with no poll, so the 48 MB were
// faulted in there). Each case runs in a thread of its own and must stop
// within 100 ms of its limit: the best of two tries, as a loaded machine can
// stall one of them.
TEST_F(LimitsTest, FreshThreadsStopWithin100msWhileBuildingLongResults) {
  const LimitCase cases[] = {
      {"atom_codes of a 1M atom",
       "format(atom(A), '~*c', [1000000, 0'a]), between(1, inf, _), atom_codes(A, _), fail", "time",
       300},
      {"atom_chars of a 1M atom",
       "format(atom(A), '~*c', [1000000, 0'a]), between(1, inf, _), atom_chars(A, _), fail", "time",
       300},
      {"string_codes of a 1M string",
       "format(string(S), '~*c', [1000000, 0'a]), between(1, inf, _), string_codes(S, _), fail",
       "time", 300},
      {"atom_codes from a 1M list",
       "format(atom(A), '~*c', [1000000, 0'a]), atom_codes(A, L), between(1, inf, _), "
       "atom_codes(_, L), fail",
       "time", 300},
      {"length of a 1M list", "between(1, inf, _), length(_, 1000000), fail", "time", 300},
      {"numlist of 1M", "between(1, inf, _), numlist(1, 1000000, _), fail", "time", 300},
      {"findall of 1M", "between(1, inf, _), findall(X, between(1, 1000000, X), _), fail", "time",
       300},
  };
  for (const LimitCase& k : cases) {
    SCOPED_TRACE(k.name);
    int64_t best = std::numeric_limits<int64_t>::max();
    for (int attempt = 0; attempt < 2 && best >= 100; ++attempt) {
      int64_t over = 0;
      std::thread fresh([&] { over = Run(k) - k.timeout_ms; });
      fresh.join();
      best = std::min(best, over);
    }
#if !defined(__SANITIZE_ADDRESS__)
    EXPECT_LT(best, 100) << k.name;
#endif
  }
}

// The memory budget counts the heap and also: findall and table stores,
// output captures, texts built outside the heap, and what the query adds
// to the program (clauses) and the atom table. Before, each of these grew
// until the time limit (or the machine's memory) ran out.
// Loops whose heap is all garbage run in constant live memory: a small
// budget must never stop them before their time limit (`repeat, fail`
// leaves a frame per turn, collected, never live; it raised
// resource_error(memory) on a quiet machine when the check before a
// collection judged the uncollected heap).
TEST_F(LimitsTest, GarbageOfALoopIsCollectedNotChargedAgainstTheBudget) {
  const LimitCase cases[] = {
      {"repeat, fail", "repeat, fail", "time", 1500, 2},
      {"between, fail", "between(1, inf, _), fail", "time", 1500, 2},
      {"a long list built and dropped", "between(1, inf, _), numlist(1, 20000, _), fail", "time",
       1500, 2},
  };
  for (const LimitCase& k : cases) {
    SCOPED_TRACE(k.name);
    const int64_t ms = Run(k);
    EXPECT_GE(ms, k.timeout_ms) << k.name << ": stopped before its time limit";
  }
}

TEST_F(LimitsTest, MemoryBudgetCountsEveryStore) {
  const LimitCase cases[] = {
      {"asserted clauses", "numlist(1, 1000, L), between(1, inf, I), assertz(big(I, L)), fail",
       "memory", 20000, 16},
      {"new atoms", "between(1, inf, I), atom_concat(atom_, I, _), fail", "memory", 20000, 8},
      {"findall store", "findall(f(X, a, b), between(1, inf, X), _)", "memory", 20000, 16},
      {"table store", "nat(_), fail", "memory", 20000, 16},
      {"output capture",
       "with_output_to(string(_), (between(1, inf, _), write(abcdefgh), fail ; true))", "memory",
       20000, 8},
      {"atomic_list_concat text",
       "length(C, 5000), maplist(=(0'x), C), atom_codes(A, C), "
       "length(As, 20000), maplist(=(A), As), atomic_list_concat(As, _)",
       "memory", 20000, 16},
      {"format text",
       "length(As, 400), maplist(=(999999), As), atomic_list_concat(As, _), "
       "format(atom(_), '~*c~*c~*c~*c~*c~*c~*c~*c~*c~*c~*c~*c', "
       "[999999, 0'x, 999999, 0'x, 999999, 0'x, 999999, 0'x, 999999, 0'x, "
       "999999, 0'x, 999999, 0'x, 999999, 0'x, 999999, 0'x, 999999, 0'x, "
       "999999, 0'x, 999999, 0'x])",
       "memory", 20000, 4},
      {"tab into a capture", "with_output_to(string(_), tab(100000000000))", "memory", 20000, 16},
      {"length of a huge list", "length(_, 1000000000)", "memory", 20000, 64},
      {"write of a shared term", "shared(40, a, T), with_output_to(string(_), write(T))", "memory",
       60000, 16},
      {"sort index", "numlist(1, 400000, L), msort(L, _)", "memory", 20000, 24},
  };
  for (const LimitCase& k : cases) {
    SCOPED_TRACE(k.name);
    const int64_t ms = Run(k);
    EXPECT_LT(ms, 15000) << k.name;
  }
  // A memory error leaves the engine working: the next query runs normally.
  EXPECT_EQ(Once("X = ok"), "X = ok");
}

TEST_F(LimitsTest, InferenceAndCancelInsideLongBuiltins) {
  Run({"inferences", "between(1, inf, _), fail", "inferences", 0, 0, 100000});
  // Cancel is polled inside a sort too, not only between calls.
  std::atomic<bool> cancel{false};
  std::thread canceller([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    cancel.store(true);
  });
  QueryOptions o;
  o.limits.cancel = &cancel;
  const auto t0 = std::chrono::steady_clock::now();
  const std::string answer = Once(
      "findall(f(X), between(1, 100000, X), L0), reverse(L0, L), between(1, inf, _), "
      "msort(L, _), fail",
      std::move(o));
  canceller.join();
  const auto ms =
      std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now() - t0)
          .count();
  EXPECT_NE(answer.find("resource_error(cancelled)"), std::string::npos) << answer;
  EXPECT_LT(ms, 200 + kSlackMs);
}

// A cyclic list is not a list: list builtins raise at once instead of
// walking it until memory runs out.
TEST_F(LimitsTest, CyclicListsAreNotLists) {
  EXPECT_EQ(Once("L = [a|L], catch(msort(L, _), error(E, _), true), E = type_error(list, _)"),
            Once("L = [a|L], E = type_error(list, L), true"));
  EXPECT_NE(Once("L = [0'a|L], catch(atom_codes(_, L), error(E, _), true), nonvar(E)"), "false");
  EXPECT_NE(Once("L = [a|L], catch(atomic_list_concat(L, _), error(E, _), true), nonvar(E)"),
            "false");
}

}  // namespace
}  // namespace somkb::engine

namespace somkb::engine {
namespace {

// QueryOptions::isolated (server asks): builtins that change the shared
// program raise permission_error(modify, program, PI); globals are private.
class IsolatedQueryTest : public testing::EngineFixture {
 protected:
  std::string Isolated(std::string_view goal) {
    QueryOptions o;
    o.isolated = true;
    return Once(goal, std::move(o));
  }
};

TEST_F(IsolatedQueryTest, ProgramChangesAreRefused) {
  Load(":- dynamic fact/1.\nfact(1).");
  const char* goals[] = {
      "assertz(fact(2))",
      "asserta(fact(0))",
      "assert(other)",
      "retract(fact(1))",
      "retractall(fact(_))",
      "abolish(fact/1)",
      "op(700, xfx, ===>)",
      "set_prolog_flag(double_quotes, atom)",
      "create_prolog_flag(x, 1, [])",
      "dynamic(d/1)",
      "discontiguous(d/1)",
      "multifile(d/1)",
      "table(d/1)",
      "consult('/nonexistent.pl')",
  };
  for (const char* goal : goals) {
    SCOPED_TRACE(goal);
    std::string answer = Isolated(goal);
    EXPECT_NE(answer.find("permission_error(modify,program,"), std::string::npos) << answer;
  }
  EXPECT_EQ(Once("findall(X, fact(X), L)"), "L = [1]");
  EXPECT_EQ(Once("X = (a ===> b)").rfind("syntax:", 0), 0u);  // no such operator
  // Reading the program still works in an isolated query.
  EXPECT_EQ(Isolated("clause(fact(X), true)"), "X = 1");
  EXPECT_EQ(Isolated("current_op(P, xfx, is)"), "P = 700");
  // Without isolation (the consulting side, `somkb prolog`) changes work.
  EXPECT_EQ(Once("assertz(fact(2)), findall(X, fact(X), L)"), "L = [1,2]");
}

TEST_F(IsolatedQueryTest, GlobalsArePrivate) {
  EXPECT_EQ(Isolated("nb_setval(k, f(1)), nb_getval(k, V)"), "V = f(1)");
  EXPECT_NE(Once("catch(nb_getval(k, _), error(E, _), true)").find("existence_error"),
            std::string::npos);
  Once("nb_setval(shared, 1)");
  EXPECT_EQ(Isolated("nb_getval(shared, V)"), "V = 1");  // shared ones are readable
  EXPECT_EQ(Isolated("nb_setval(shared, 2), nb_getval(shared, V)"), "V = 2");
  EXPECT_EQ(Once("nb_getval(shared, V)"), "V = 1");  // and stay unchanged
}

}  // namespace
}  // namespace somkb::engine
namespace somkb::engine {
namespace {

// Atom collection (issue 13): atoms a query makes are freed when it ends,
// so a service answering fresh atoms for hours keeps a flat atom table;
// atoms that reach the program (assert, op, flags, globals) stay.
class AtomGcTest : public testing::EngineFixture {
 protected:
  int64_t Atoms() {
    std::string a = Once("statistics(atoms, N)");
    return std::stoll(a.substr(a.find('=') + 1));
  }
  static size_t RssBytes() {
    std::FILE* f = std::fopen("/proc/self/statm", "r");
    if (f == nullptr) return 0;
    long pages = 0, rss = 0;
    const int n = std::fscanf(f, "%ld %ld", &pages, &rss);
    std::fclose(f);
    return n == 2 ? static_cast<size_t>(rss) * 4096 : 0;
  }
};

TEST_F(AtomGcTest, FreshAtomsOfFinishedQueriesAreFreed) {
  // 100k queries, each making two atoms of ~200 bytes never seen before
  // (10 k pairs in the first pass give the baseline: allocator arenas settle).
  const std::string pad(200, 'p');
  auto run = [&](int from, int to) {
    for (int i = from; i < to; ++i) {
      const std::string goal = "atom_concat(" + pad + ", " + std::to_string(i) +
                               ", A), atom_concat(A, x, B), atom_length(B, L)";
      ASSERT_EQ(Once(goal), "A = " + pad + std::to_string(i) + ", B = " + pad + std::to_string(i) +
                                "x, L = " + std::to_string(201 + std::to_string(i).size()))
          << i;
    }
  };
  run(0, 10000);
  const int64_t atoms0 = Atoms();
  const size_t rss0 = RssBytes();
  run(10000, 100000);
  const int64_t atoms1 = Atoms();
  const size_t rss1 = RssBytes();
  std::printf(
      "[ atoms ] after 10k queries: %lld atoms, RSS %.1f MiB; after 100k: %lld atoms, RSS %.1f "
      "MiB\n",
      static_cast<long long>(atoms0), rss0 / 1048576.0, static_cast<long long>(atoms1),
      rss1 / 1048576.0);
  EXPECT_EQ(atoms1, atoms0);
  // Kept, 180k such atoms would be over 40 MiB. Under AddressSanitizer freed
  // memory sits in its quarantine (up to 256 MiB), so RSS says nothing there;
  // the atom count above is the check that holds in every build.
#if !defined(__SANITIZE_ADDRESS__)
  if (rss0 != 0) {
    EXPECT_LT(rss1, rss0 + (8u << 20));
  }
#endif
}

TEST_F(AtomGcTest, AtomsThatReachTheProgramSurvive) {
  Load(":- dynamic kept/1.");
  for (int i = 0; i < 50; ++i) {
    const std::string n = std::to_string(i);
    Once("atom_concat(kept_atom_, " + n + ", A), assertz(kept(A)), atom_concat(gone_, " + n +
         ", _)");
    Once("atom_concat(global_atom_, " + n + ", A), nb_setval(A, f(A)), atom_concat(op_, " + n +
         ", O), op(700, xfx, O)");
    Once("atom_concat(flag_, " + n + ", F), atom_concat(val_, " + n +
         ", V), create_prolog_flag(F, V, [])");
  }
  // Churn: other queries make (and free) many atoms, reusing freed slots.
  for (int i = 0; i < 2000; ++i) Once("atom_concat(churn_, " + std::to_string(i) + ", _)");
  EXPECT_EQ(
      Once("findall(X, kept(X), L), length(L, N), L = [F|_], last(L, Z)"),
      "L = " + std::string("[") +
          [] {
            std::string l;
            for (int i = 0; i < 50; ++i)
              l += (i ? "," : "") + std::string("kept_atom_") + std::to_string(i);
            return l;
          }() +
          "], N = 50, F = kept_atom_0, Z = kept_atom_49");
  EXPECT_EQ(Once("nb_getval(global_atom_7, V)"), "V = f(global_atom_7)");
  EXPECT_EQ(Once("X = (a op_9 b), X =.. L"), "X = (a op_9 b), L = [op_9,a,b]");
  EXPECT_EQ(Once("current_prolog_flag(flag_3, V)"), "V = val_3");
  // The query's own fresh atoms are there for its answers, and for its next solutions.
  auto q = engine_->StartQuery("between(1, 3, I), atom_concat(sol_, I, A)");
  ASSERT_TRUE(q.ok());
  for (int i = 1; i <= 3; ++i) {
    auto r = q->Next();
    ASSERT_TRUE(r.ok() && *r);
    Once("atom_concat(sol_, 1, _), atom_concat(other_, " + std::to_string(i) + ", _)");
    EXPECT_EQ(q->value("A").AtomText(), "sol_" + std::to_string(i));
  }
  // A name interned again after it was freed is the same text.
  EXPECT_EQ(Once("atom_concat(gone_, 3, A), atom_length(A, N)"), "A = gone_3, N = 6");
}

}  // namespace
}  // namespace somkb::engine
