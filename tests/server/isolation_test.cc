// SPDX-License-Identifier: BSD-3-Clause
//
// One ask fails alone (issue 13): asks are isolated from each other (no ask
// changes the rules, operators, flags or globals another client sees), their
// KB writes are durable tells that a read-only ask or server refuses, tell
// and ask expand prefixes with the same table, and the bad asks
// (cyclic terms, runaway builtins) get an error or a finite answer while a
// second client keeps getting answers.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "server/kb_test_util.h"
#include "server/test_util.h"
#include "somkb/reason/knowledge_base.h"
#include "somkb/server/client.h"
#include "somkb/server/kb_backend.h"
#include "somkb/server/server.h"

namespace somkb::server {
namespace {

using nlohmann::json;
using nlohmann::ordered_json;
using testing::TempDir;

class IsolationTest : public ::testing::Test {
 protected:
  void StartServer(bool read_only, bool allow_file_access = false) {
    if (!kb_) {
      auto kb = reason::KnowledgeBase::Open(dir_.Sub("kb.db"));
      ASSERT_TRUE(kb.ok()) << kb.status();
      kb_ = std::move(kb).value();
      backend_ = std::make_unique<KbBackend>(kb_.get());
    }
    server_.reset();
    ServerOptions o;
    o.socket_path = dir_.Sub(read_only ? "ro.sock" : "kb.sock");
    o.max_memory_bytes = 32u << 20;
    o.read_only = read_only;
    o.allow_file_access = allow_file_access;
    auto s = Server::Start(backend_.get(), o);
    ASSERT_TRUE(s.ok()) << s.status();
    server_ = std::move(s).value();
    socket_ = o.socket_path;
  }
  void SetUp() override { StartServer(false); }

  std::unique_ptr<Client> Connect() {
    auto c = Client::Connect(socket_);
    EXPECT_TRUE(c.ok()) << c.status();
    return c.ok() ? std::move(c).value() : nullptr;
  }

  // Solutions of an ask; *err gets the error status (OK when it succeeded).
  static std::vector<json> Ask(Client& c,
                               const std::string& goal,
                               Status* err = nullptr,
                               bool read_only = false,
                               uint32_t timeout_ms = 5000) {
    AskRequest a;
    a.query = goal;
    a.timeout_ms = timeout_ms;
    a.read_only = read_only;
    return testing::AskAll(c, a, err);
  }

  TempDir dir_;
  std::unique_ptr<reason::KnowledgeBase> kb_;
  std::unique_ptr<KbBackend> backend_;
  std::unique_ptr<Server> server_;
  std::string socket_;
};

// Every builtin that changes the program is refused in an ask with
// permission_error(modify, program, PI); another client sees nothing of it.
TEST_F(IsolationTest, AsksCannotChangeTheProgramOthersSee) {
  auto a = Connect();
  auto b = Connect();
  ASSERT_TRUE(a && b);
  ASSERT_TRUE(a->Call({{"op", "tell"}, {"clauses", ":- dynamic counter/1.\ncounter(0)."}}).ok());
  const char* changes[] = {
      "assertz(counter(1))",
      "asserta(counter(2))",
      "assert(intruder)",
      "retract(counter(0))",
      "retractall(counter(_))",
      "abolish(counter/1)",
      "op(700, xfx, ===>)",
      "set_prolog_flag(double_quotes, atom)",
      "dynamic(fresh/1)",
      "consult('/nonexistent.pl')",
      "create_prolog_flag(f, 1, [])",
      "rdf_register_prefix(evil, 'http://evil.example/#')",
  };
  for (const char* goal : changes) {
    SCOPED_TRACE(goal);
    Status err;
    Ask(*a, goal, &err);
    EXPECT_EQ(err.message().rfind("exception:", 0), 0u) << err;
    EXPECT_NE(err.message().find("permission_error(modify,program"), std::string::npos) << err;
  }
  // The other client's view is unchanged.
  auto r = Ask(*b, "findall(N, counter(N), Ns)");
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0]["Ns"], json::array({0}));
  Status err;
  Ask(*b, "X = (a ===> b)", &err);
  EXPECT_EQ(err.message().rfind("syntax_error:", 0), 0u) << err;  // no such operator
  EXPECT_EQ(Ask(*b, "X = \"ab\", string(X)").size(), 1u);         // double_quotes unchanged
  Ask(*b, "rdf_global_id(evil:x, I)", &err);
  EXPECT_FALSE(err.ok());
  // Reading the program is fine, and so are backtrackable and private globals.
  EXPECT_EQ(Ask(*a, "clause(counter(X), true)").size(), 1u);
  EXPECT_EQ(Ask(*a, "nb_setval(k, 1), nb_getval(k, V), V == 1").size(), 1u);
  Ask(*b, "nb_getval(k, _)", &err);
  EXPECT_NE(err.message().find("existence_error"), std::string::npos) << err;
}

// Two clients at once: one keeps trying to change the program, the other
// keeps asking; the asker always sees the told program.
TEST_F(IsolationTest, ConcurrentClientsSeeOnlyToldChanges) {
  ASSERT_TRUE(
      Connect()->Call({{"op", "tell"}, {"clauses", ":- dynamic seen/1.\nseen(told)."}}).ok());
  std::atomic<bool> stop{false};
  std::atomic<int> refused{0};
  std::thread writer([&] {
    auto c = Connect();
    while (!stop.load()) {
      Status err;
      Ask(*c, "assertz(seen(intruder)), op(200, xfy, seen)", &err);
      if (err.message().find("permission_error") != std::string::npos) refused.fetch_add(1);
    }
  });
  auto reader = Connect();
  int wrong = 0;
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  for (int i = 0; i < 100 || (refused.load() < 5 && std::chrono::steady_clock::now() < give_up);
       ++i) {
    auto r = Ask(*reader, "findall(X, seen(X), L)");
    if (r.size() != 1 || r[0]["L"] != json::array({"told"})) ++wrong;
  }
  stop.store(true);
  writer.join();
  EXPECT_EQ(wrong, 0);
  EXPECT_GT(refused.load(), 0);
}

// rdf_assert from an ask is a durable tell: done when the call succeeds,
// seen by the next ask of any client and after a reopen. A read-only ask
// (or a read-only server) refuses it.
TEST_F(IsolationTest, KbWritesFromAsksAreDurableTellsAndRefusableWhenReadOnly) {
  auto a = Connect();
  auto b = Connect();
  ASSERT_TRUE(a && b);
  ASSERT_EQ(Ask(*a, "rdf_assert(knowrob:'Cup1300', rdf:type, knowrob:'Cup')").size(), 1u);
  EXPECT_EQ(Ask(*b, "rdf(knowrob:'Cup1300', rdf:type, knowrob:'Cup')").size(), 1u);
  Status err;
  Ask(*a, "rdf_assert(knowrob:'Cup1301', rdf:type, knowrob:'Cup')", &err, /*read_only=*/true);
  EXPECT_NE(err.message().find("permission_error(modify,knowledge_base,rdf_assert/3)"),
            std::string::npos)
      << err;
  Ask(*a, "rdf_retractall(knowrob:'Cup1300', _, _)", &err, true);
  EXPECT_NE(err.message().find("permission_error(modify,knowledge_base"), std::string::npos) << err;
  Ask(*a, "perceive(knowrob:'Cup1300', [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1], 1700000000)", &err,
      true);
  EXPECT_NE(err.message().find("permission_error(modify,knowledge_base,perceive/3)"),
            std::string::npos)
      << err;
  EXPECT_TRUE(Ask(*b, "rdf(knowrob:'Cup1301', _, _)").empty());
  // Reads work in a read-only ask.
  EXPECT_EQ(Ask(*a, "rdf(knowrob:'Cup1300', rdf:type, _)", nullptr, true).size(), 1u);

  // A read-only server: every write op is refused with code read_only, and
  // asks cannot write either; reads go on.
  a.reset();
  b.reset();
  StartServer(true);
  auto ro = Connect();
  ASSERT_TRUE(ro);
  auto tell =
      ro->Call({{"op", "tell"}, {"triples", {{"knowrob:Cup1302", "rdf:type", "knowrob:Cup"}}}});
  EXPECT_EQ(tell.status().message().rfind("read_only:", 0), 0u) << tell.status();
  auto forget = ro->Call({{"op", "forget"}, {"triples", {{"knowrob:Cup1300", nullptr, nullptr}}}});
  EXPECT_EQ(forget.status().message().rfind("read_only:", 0), 0u) << forget.status();
  Ask(*ro, "rdf_assert(knowrob:'Cup1303', rdf:type, knowrob:'Cup')", &err);
  EXPECT_NE(err.message().find("permission_error(modify,knowledge_base"), std::string::npos) << err;
  EXPECT_EQ(Ask(*ro, "rdf(knowrob:'Cup1300', rdf:type, _)").size(), 1u);
  EXPECT_TRUE(Ask(*ro, "rdf(knowrob:'Cup1302', _, _)").empty());

  // The asked write was durable: it is there after a reopen.
  ro.reset();
  server_.reset();
  backend_.reset();
  kb_.reset();
  auto kb = reason::KnowledgeBase::Open(dir_.Sub("kb.db"));
  ASSERT_TRUE(kb.ok()) << kb.status();
  reason::AskOptions o;
  auto answers = (*kb)->Ask("rdf(knowrob:'Cup1300', rdf:type, knowrob:'Cup')", o);
  ASSERT_TRUE(answers.ok()) << answers.status();
  reason::Solution sol;
  auto more = (*answers)->Next(&sol);
  ASSERT_TRUE(more.ok()) << more.status();
  EXPECT_TRUE(*more);
}

// A connection that says hello with "read_only":true has every write of its
// own refused (tell, forget, perceive, load, import: code read_only; asked
// rdf_assert/perceive: permission_error), for good, while another connection
// of the same server still writes and the read-only one sees its writes.
TEST_F(IsolationTest, ReadOnlyConnectionRefusesItsWritesWhileOthersWrite) {
  auto ro = Connect();
  auto rw = Connect();
  ASSERT_TRUE(ro && rw);
  auto hello = ro->Call({{"op", "hello"}, {"read_only", true}});
  ASSERT_TRUE(hello.ok()) << hello.status();
  EXPECT_EQ((*hello)["read_only"], true);
  EXPECT_EQ((*hello)["protocol"], 1);
  auto plain = rw->Call({{"op", "hello"}});
  ASSERT_TRUE(plain.ok()) << plain.status();
  EXPECT_EQ((*plain)["read_only"], false);

  const json writes[] = {
      {{"op", "tell"}, {"triples", {{"knowrob:Cup1400", "rdf:type", "knowrob:Cup"}}}},
      {{"op", "tell"}, {"clauses", "ro_fact(1)."}},
      {{"op", "forget"}, {"triples", {{nullptr, nullptr, nullptr}}}},
      {{"op", "perceive"},
       {"object", "http://knowrob.org/kb/knowrob.owl#Cup1400"},
       {"pose", {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}}},
      {{"op", "load"}, {"path", dir_.Sub("missing.ttl")}},
      {{"op", "import"}, {"capture", dir_.Sub("no_capture")}},
  };
  for (const json& w : writes) {
    SCOPED_TRACE(w.dump());
    auto r = ro->Call(w);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.status().message().rfind("read_only:", 0), 0u) << r.status();
  }
  Status err;
  Ask(*ro, "rdf_assert(knowrob:'Cup1401', rdf:type, knowrob:'Cup')", &err);
  EXPECT_NE(err.message().find("permission_error(modify,knowledge_base,rdf_assert/3)"),
            std::string::npos)
      << err;
  Ask(*ro, "perceive(knowrob:'Cup1401', [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1], 1700000000)", &err);
  EXPECT_NE(err.message().find("permission_error(modify,knowledge_base,perceive/3)"),
            std::string::npos)
      << err;
  // It stays read-only: a second hello cannot lift it (a new connection can write).
  auto lift = ro->Call({{"op", "hello"}, {"read_only", false}});
  ASSERT_FALSE(lift.ok());
  EXPECT_EQ(lift.status().message().rfind("read_only:", 0), 0u) << lift.status();
  auto again =
      ro->Call({{"op", "tell"}, {"triples", {{"knowrob:Cup1402", "rdf:type", "knowrob:Cup"}}}});
  EXPECT_FALSE(again.ok());

  // The other connection writes, by tell and from an ask; the read-only one reads both.
  auto told =
      rw->Call({{"op", "tell"}, {"triples", {{"knowrob:Cup1403", "rdf:type", "knowrob:Cup"}}}});
  ASSERT_TRUE(told.ok()) << told.status();
  ASSERT_EQ(Ask(*rw, "rdf_assert(knowrob:'Cup1404', rdf:type, knowrob:'Cup')").size(), 1u);
  EXPECT_EQ(Ask(*ro, "rdf(knowrob:'Cup1403', rdf:type, knowrob:'Cup')").size(), 1u);
  EXPECT_EQ(Ask(*ro, "rdf(knowrob:'Cup1404', rdf:type, knowrob:'Cup')").size(), 1u);
  EXPECT_TRUE(Ask(*rw, "rdf(knowrob:'Cup1400', _, _)").empty());
  EXPECT_TRUE(Ask(*rw, "rdf(knowrob:'Cup1401', _, _)").empty());
  // A bad read_only value is a bad_field, not a silent write permission.
  auto bad = rw->Call({{"op", "hello"}, {"read_only", "yes"}});
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.status().message().rfind("bad_field:", 0), 0u) << bad.status();
}

// Asks that make atoms never seen before leave the server's atom table as
// it was (they are freed with each ask); an atom told in a clause, or
// asserted into the KB from an ask, is kept and reads back the same.
TEST_F(IsolationTest, FreshAtomsOfAsksAreFreedAndToldOnesKept) {
  auto c = Connect();
  ASSERT_TRUE(c);
  ASSERT_TRUE(c->Call({{"op", "tell"}, {"clauses", "told_fresh(somkb_told_atom_1)."}}).ok());
  ASSERT_EQ(Ask(*c, "rdf_assert(knowrob:'Cup_fresh_1500', rdf:type, knowrob:'Cup')").size(), 1u);
  auto atoms = [&] {
    auto sols = Ask(*c, "statistics(atoms, N)");
    return sols.size() == 1 ? sols[0]["N"].get<int64_t>() : -1;
  };
  for (int i = 0; i < 20; ++i)  // the first asks intern what any ask needs
    Ask(*c, "atom_concat(warm_, " + std::to_string(i) +
                ", A), atom_concat(A, y, _), rdf(knowrob:'Cup_fresh_1500', _, _)");
  const int64_t before = atoms();
  for (int i = 0; i < 300; ++i) {
    auto sols = Ask(*c, "atom_concat(somkb_fresh_" + std::to_string(i) +
                            "_, x, P), atom_concat(P, y, A), rdf(knowrob:'Cup_fresh_1500', _, _)");
    ASSERT_EQ(sols.size(), 1u) << i;
    EXPECT_EQ(sols[0]["A"], "somkb_fresh_" + std::to_string(i) + "_xy");
  }
  EXPECT_EQ(atoms(), before);
  auto told = Ask(*c, "told_fresh(X)");
  ASSERT_EQ(told.size(), 1u);
  EXPECT_EQ(told[0]["X"], "somkb_told_atom_1");
  EXPECT_EQ(Ask(*c, "rdf(knowrob:'Cup_fresh_1500', rdf:type, knowrob:'Cup')").size(), 1u);
}

// Asks touch the server's files only when it was started with
// --allow-file-access: without it rdf_load/rdf_save raise a permission_error
// that names the flag; with it they work (consult stays refused: isolation).
TEST_F(IsolationTest, FileAccessOnlyWhereTheServerAllowsIt) {
  const std::string ttl = dir_.Sub("a.ttl");
  std::ofstream(ttl) << "<http://e.org/a> <http://e.org/b> <http://e.org/c> .\n";
  const std::string out = dir_.Sub("saved.owl");
  auto c = Connect();
  ASSERT_TRUE(c);
  for (const std::string& goal : {"rdf_load('" + ttl + "')", "rdf_save('" + out + "')"}) {
    Status err;
    Ask(*c, goal, &err);
    EXPECT_NE(err.message().find("permission_error(access,source_sink"), std::string::npos)
        << goal << ": " << err;
    EXPECT_NE(err.message().find("--allow-file-access"), std::string::npos) << goal << ": " << err;
  }
  EXPECT_FALSE(std::filesystem::exists(out));
  c.reset();
  StartServer(false, /*allow_file_access=*/true);
  auto d = Connect();
  ASSERT_TRUE(d);
  EXPECT_EQ(Ask(*d, "rdf_load('" + ttl + "'), rdf('http://e.org/a', P, _)").size(), 1u);
  EXPECT_EQ(Ask(*d, "rdf_save('" + out + "')").size(), 1u);
  EXPECT_TRUE(std::filesystem::exists(out));
  Status err;
  Ask(*d, "consult('" + ttl + "')", &err);
  EXPECT_NE(err.message().find("permission_error(modify,program,consult/1)"), std::string::npos)
      << err;
}

// Streams, the environment and processes in served asks: open/3,4 and
// http_open/3 only with --allow-file-access; setenv/2, unsetenv/1 and
// process_create/3 never (every served ask is isolated).
TEST_F(IsolationTest, StreamsEnvironmentAndProcessesInServedAsks) {
  const std::string file = dir_.Sub("notes.txt");
  std::ofstream(file) << "first\n";
  auto c = Connect();
  ASSERT_TRUE(c);
  for (const std::string& goal : {"open('" + file + "', read, S), read_line_to_string(S, L)",
                                  "open('" + file + "', write, _, [])",
                                  std::string("http_open('http://127.0.0.1:9/', _, [])")}) {
    Status err;
    Ask(*c, goal, &err);
    EXPECT_NE(err.message().find("permission_error(access,source_sink"), std::string::npos)
        << goal << ": " << err;
    EXPECT_NE(err.message().find("--allow-file-access"), std::string::npos) << goal << ": " << err;
  }
  for (const std::string& goal :
       {std::string("setenv(somkb_iso_var, 1)"), std::string("unsetenv('PATH')"),
        std::string("process_create(path(touch), ['" + dir_.Sub("made") + "'], [])")}) {
    Status err;
    Ask(*c, goal, &err);
    EXPECT_NE(err.message().find("permission_error("), std::string::npos) << goal << ": " << err;
  }
  EXPECT_EQ(std::getenv("somkb_iso_var"), nullptr);
  EXPECT_NE(std::getenv("PATH"), nullptr);
  EXPECT_FALSE(std::filesystem::exists(dir_.Sub("made")));
  c.reset();
  StartServer(false, /*allow_file_access=*/true);
  auto d = Connect();
  ASSERT_TRUE(d);
  auto r = Ask(*d, "open('" + file + "', read, S), read_line_to_string(S, L), close(S)");
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0]["L"], "first");
  Status err;
  Ask(*d, "process_create(path(true), [], [])", &err);
  EXPECT_NE(err.message().find("permission_error(create,process"), std::string::npos) << err;
}

// One prefix table: a tell of unit:Centimeter (and qudt:, computable:, ...)
// stores the IRI an ask of the same prefixed name finds.
TEST_F(IsolationTest, TellAndAskShareOnePrefixTable) {
  auto c = Connect();
  ASSERT_TRUE(c);
  auto ack = c->Call({{"op", "tell"},
                      {"triples",
                       {{"knowrob:Cup1400", "qudt:unit", "unit:Centimeter"},
                        {"somkb:Thing1", "rdf:type", "owl:Thing"}}}});
  ASSERT_TRUE(ack.ok()) << ack.status();
  auto r = Ask(*c, "rdf(knowrob:'Cup1400', qudt:unit, U)");
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0]["U"], "http://qudt.org/vocab/unit#Centimeter");
  EXPECT_EQ(Ask(*c, "rdf(knowrob:'Cup1400', qudt:unit, unit:'Centimeter')").size(), 1u);
  EXPECT_EQ(Ask(*c, "rdf(somkb:'Thing1', rdf:type, owl:'Thing')").size(), 1u);
  // Not a prefix: an IRI with a scheme, and an unknown prefix, are kept.
  ASSERT_TRUE(
      c->Call({{"op", "tell"},
               {"triples", {{"urnx:thing", "http://example.org/p", "http://example.org/o"}}}})
          .ok());
  EXPECT_EQ(Ask(*c, "rdf('urnx:thing', 'http://example.org/p', 'http://example.org/o')").size(),
            1u);
}

// The cases through the server: each gets an error line or a finite
// answer, the server stays up, and a second client keeps getting answers.
TEST_F(IsolationTest, BadAsksFailAloneWhileAnotherClientIsServed) {
  std::atomic<bool> stop{false};
  std::atomic<int> served{0}, failed{0};
  std::thread other([&] {
    auto c = Connect();
    while (!stop.load()) {
      Status err;
      auto r = Ask(*c, "X = 1", &err);
      if (err.ok() && r.size() == 1)
        served.fetch_add(1);
      else
        failed.fetch_add(1);
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  });
  auto bad = Connect();
  ASSERT_TRUE(bad);
  struct Case {
    const char* goal;
    // Prefix of the error message, "" for a finite answer, "limit" for the
    // time or the memory limit (whichever a loaded machine reaches first).
    const char* expect;
  };
  const Case cases[] = {
      {"X = f(X)", ""},
      {"X = f(X), Y = f(Y), X == Y", ""},
      {"X = f(X), Y = f(Y), X = Y", ""},
      {"X = f(X), copy_term(X, Y)", ""},
      {"X = f(X), assertz(p(X))", "exception:"},
      {"X = f(X), with_output_to(string(S), write(X))", ""},
      // Time or the 32 MB budget, whichever comes first (the sort's buffers
      // are charged before they are made): on an idle machine, memory.
      {"numlist(1, 300000, L), between(1, inf, _), msort(L, _), fail", "limit"},
      {"between(1, inf, I), atom_concat(a, I, _), fail", "limit"},
      {"length(L, 2000), maplist(=(0'a), L), atom_codes(A, L), sub_atom(A, _, _, _, S), S == b",
       "timeout:"},
      {"findall(X, between(1, inf, X), _)", "limit"},
  };
  for (const Case& k : cases) {
    SCOPED_TRACE(k.goal);
    Status err;
    const auto t0 = std::chrono::steady_clock::now();
    auto r = Ask(*bad, k.goal, &err, false, 500);
    const auto ms =
        std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now() - t0)
            .count();
    if (*k.expect == '\0') {
      EXPECT_TRUE(err.ok()) << err;
      EXPECT_EQ(r.size(), 1u);
    } else if (std::string(k.expect) == "limit") {
      EXPECT_TRUE(err.message().rfind("timeout:", 0) == 0 ||
                  err.message().rfind("resource:", 0) == 0)
          << err;
    } else {
      EXPECT_EQ(err.message().rfind(k.expect, 0), 0u) << err;
    }
    EXPECT_LT(ms, 500 + 2500);
  }
  stop.store(true);
  other.join();
  EXPECT_GT(served.load(), 0);
  EXPECT_EQ(failed.load(), 0);
}

}  // namespace
}  // namespace somkb::server
