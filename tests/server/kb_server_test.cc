// SPDX-License-Identifier: BSD-3-Clause
//
// The server over the real KnowledgeBase: answers equal the KB's own, tells
// are durable, errors carry the right codes, the REPL, and the crash test.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>

#include <climits>
#include <filesystem>
#include <functional>
#include <limits>
#include <optional>
#include <random>
#include <set>
#include <sstream>
#include <thread>

#include "server/kb_test_util.h"
#include "server/test_util.h"
#include "somkb/reason/knowledge_base.h"
#include "somkb/server/client.h"
#include "somkb/server/kb_backend.h"
#include "somkb/server/repl.h"
#include "somkb/server/server.h"

namespace somkb::server {
namespace {

using nlohmann::json;
using nlohmann::ordered_json;
using testing::ConnectWhileAlive;
using testing::ForkKbServer;
using testing::TempDir;

constexpr const char* kPaperQuery =
    "rdf_triple(knowrob:'in-ContGeneric', knowrob:'Cup67', B), rdf_has(B, "
    "knowrob:openingTrajectory, Traj), "
    "findall(P, rdf_has(Traj, knowrob:pointOnTrajectory, P), Points)";

std::string KitchenPath() { return std::string(SOMKB_SOURCE_DIR) + "/data/kitchen.ttl"; }

class KbServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto kb = reason::KnowledgeBase::OpenMemory();
    ASSERT_TRUE(kb.ok()) << kb.status();
    kb_ = std::move(kb).value();
    backend_ = std::make_unique<KbBackend>(kb_.get());
    ServerOptions o;
    o.socket_path = dir_.Sub("kb.sock");
    // Small, so that a goal allocating without end reaches the budget in a
    // fraction of a second even on a loaded machine (see ErrorsGetStableCodes).
    o.max_memory_bytes = 16u << 20;
    auto s = Server::Start(backend_.get(), o);
    ASSERT_TRUE(s.ok()) << s.status();
    server_ = std::move(s).value();
    auto c = Client::Connect(o.socket_path);
    ASSERT_TRUE(c.ok()) << c.status();
    client_ = std::move(c).value();
  }
  std::vector<json> Ask(const std::string& goal,
                        Status* err = nullptr,
                        bool text = false,
                        uint32_t timeout_ms = 5000) {
    AskRequest a;
    a.query = goal;
    a.text_format = text;
    a.timeout_ms = timeout_ms;
    return testing::AskAll(*client_, a, err);
  }
  TempDir dir_;
  std::unique_ptr<reason::KnowledgeBase> kb_;
  std::unique_ptr<KbBackend> backend_;
  std::unique_ptr<Server> server_;
  std::unique_ptr<Client> client_;
};

TEST_F(KbServerTest, PaperQueryOverTheSocketEqualsTheKbsAnswer) {
  if (!std::filesystem::exists(KitchenPath())) GTEST_SKIP() << "data/kitchen.ttl is not generated";
  auto load = client_->Call({{"op", "load"}, {"path", KitchenPath()}});
  ASSERT_TRUE(load.ok()) << load.status();
  EXPECT_GT((*load)["count"].get<int>(), 100);
  std::vector<json> got = Ask(kPaperQuery);
  auto want = kb_->AskAll(kPaperQuery);
  ASSERT_TRUE(want.ok()) << want.status();
  ASSERT_EQ(got.size(), want->size());
  ASSERT_FALSE(got.empty())
      << "the demo kitchen has Cup67 in a container with an opening trajectory";
  for (size_t i = 0; i < got.size(); ++i) EXPECT_EQ(got[i], json::parse((*want)[i].ToJson()));
  const json& s = got[0];
  EXPECT_EQ(s["B"].get<std::string>().rfind("http://knowrob.org/kb/knowrob.owl#", 0), 0u);
  ASSERT_TRUE(s["Points"].is_array());
  EXPECT_GE(s["Points"].size(), 2u);
  // Text format is the KB's writeq text.
  std::vector<json> text = Ask(kPaperQuery, nullptr, true);
  ASSERT_EQ(text.size(), 1u);
  EXPECT_EQ(text[0]["B"], (*want)[0].bindings[0].value.ToText());
}

TEST_F(KbServerTest, ValuesAreEncodedAsDocumented) {
  std::vector<json> r =
      Ask("X = 42, Y = 2.5, Z = [a, \"s\", f(1, g)], W = _, A = 'http://x.org/a#b'");
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0]["X"], 42);
  EXPECT_DOUBLE_EQ(r[0]["Y"].get<double>(), 2.5);
  ASSERT_TRUE(r[0]["Z"].is_array());
  EXPECT_EQ(r[0]["Z"][0], "a");
  EXPECT_EQ(r[0]["Z"][1], "s");
  EXPECT_EQ(r[0]["Z"][2], (json{{"functor", "f"}, {"args", {1, "g"}}}));
  EXPECT_TRUE(r[0]["W"].contains("var"));
  EXPECT_EQ(r[0]["A"], "http://x.org/a#b");
}

TEST(KbBackendJsonTest, ValuesWrittenInPlaceAreTheBytesOfValueToJson) {
  // Solutions are written straight from the KB's values (AppendValueJson),
  // not through JSON trees: the bytes must be those the trees dumped.
  using K = reason::Value::Kind;
  std::mt19937 rng(3);
  const std::vector<std::string> pieces = {"a",
                                           "http://knowrob.org/kb/knowrob.owl#Cup67",
                                           "\"",
                                           "\\",
                                           "\n",
                                           "\t",
                                           "\x01",
                                           "\x1f",
                                           "\x7f",
                                           "\xc3\xa9",
                                           "\xe2\x82\xac",
                                           "\xff",
                                           "\xc3",
                                           "",
                                           " ",
                                           "literal",
                                           "type",
                                           "lang"};
  auto text = [&] {
    std::string t;
    for (int n = static_cast<int>(rng() % 4); n > 0; --n) t += pieces[rng() % pieces.size()];
    return t;
  };
  std::function<reason::Value(int)> make = [&](int depth) {
    reason::Value v;
    const int kind = static_cast<int>(rng() % (depth > 3 ? 6 : 10));
    switch (kind) {
      case 0:
        v.kind = K::kAtom;
        v.text = text();
        break;
      case 1:
        v.kind = K::kString;
        v.text = text();
        break;
      case 2: {
        v.kind = K::kInteger;
        const int64_t ints[] = {0, -1, 42, INT64_MIN, INT64_MAX};
        v.integer = ints[rng() % 5];
        break;
      }
      case 3: {
        v.kind = K::kFloat;
        const double reals[] = {0.0,
                                -0.0,
                                2.5,
                                0.1,
                                1e300,
                                -3.25e-10,
                                1.0 / 3.0,
                                std::numeric_limits<double>::infinity(),
                                -std::numeric_limits<double>::infinity(),
                                std::numeric_limits<double>::quiet_NaN()};
        v.real = reals[rng() % 10];
        break;
      }
      case 4:
        v.kind = K::kVariable;
        v.text = "_G" + std::to_string(rng() % 100);
        break;
      case 5:
        v.kind = K::kTerm;
        v.text = text();
        break;
      case 6:
        v.kind = K::kList;
        for (int n = static_cast<int>(rng() % 4); n > 0; --n) v.args.push_back(make(depth + 1));
        break;
      default: {
        // Compounds, among them the literal forms ValueToJson special-cases.
        v.kind = K::kCompound;
        const int form = static_cast<int>(rng() % 4);
        if (form == 0) {
          v.text = "literal";
          reason::Value inner;
          inner.kind = K::kCompound;
          inner.text = rng() % 2 ? "type" : "lang";
          inner.args = {make(depth + 1), make(depth + 1)};
          v.args = {std::move(inner)};
        } else if (form == 1) {
          v.text = "literal";
          v.args = {make(depth + 1)};
        } else {
          v.text = form == 2 ? "-" : text();
          for (int n = static_cast<int>(rng() % 3); n > 0; --n) v.args.push_back(make(depth + 1));
        }
        break;
      }
    }
    return v;
  };
  for (int i = 0; i < 3000; ++i) {
    const reason::Value v = make(0);
    std::string got;
    AppendValueJson(v, &got);
    ASSERT_EQ(got, ValueToJson(v).dump(-1, ' ', false, json::error_handler_t::replace))
        << "value " << i << ": " << v.ToText();
  }
}

TEST_F(KbServerTest, AllPairsOverTheSocketEqualTheKbsAnswer) {
  // 40 nested boxes: 780 pairs or more, a solution line longer than one read.
  for (int i = 0; i < 40; ++i) {
    const std::string obj = "http://knowrob.org/kb/knowrob.owl#Nested" + std::to_string(i);
    const double s = 1.0 - 0.02 * i;
    ASSERT_TRUE(kb_->Record([&](som::Writer& w) { return w.Dimensions(obj, s, s, s); }).ok());
    ASSERT_TRUE(
        kb_->Perceive(obj, {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}, 1000 + i).ok());
  }
  const std::string q = "findall(X-Y, holds(in_ContGeneric(X, Y)), L), length(L, N)";
  auto want = kb_->AskAll(q);
  ASSERT_TRUE(want.ok()) << want.status();
  ASSERT_EQ(want->size(), 1u);
  ASSERT_EQ((*want)[0].bindings.size(), 4u);  // X, Y, L, N
  const reason::Value& list = (*want)[0].bindings[2].value;
  const int64_t count = (*want)[0].bindings[3].value.integer;
  EXPECT_GE(count, 780) << "every smaller box is in every larger one (and more within the margin)";
  for (int round = 0; round < 2; ++round) {  // the second from the kept pairs
    std::vector<json> got = Ask(q);
    ASSERT_EQ(got.size(), 1u);
    EXPECT_GT(got[0]["L"].dump().size(), size_t{1} << 16);
    EXPECT_EQ(got[0]["L"], ValueToJson(list));
    EXPECT_EQ(got[0]["N"], count);
    std::vector<json> text = Ask(q, nullptr, true);
    ASSERT_EQ(text.size(), 1u);
    EXPECT_EQ(text[0]["L"], list.ToText());
    // Unparsed, the same line.
    AskRequest a;
    a.query = q;
    std::vector<std::string> lines;
    auto n = client_->AskRaw(a, [&](std::string_view line) {
      lines.emplace_back(line);
      return true;
    });
    ASSERT_TRUE(n.ok()) << n.status();
    EXPECT_EQ(*n, 1u);
    ASSERT_EQ(lines.size(), 1u);
    EXPECT_EQ(json::parse(lines[0])["solution"], got[0]);
  }
  // An error ends a raw ask as it ends a parsed one.
  AskRequest bad;
  bad.query = "no_such_predicate_here(X)";
  auto n = client_->AskRaw(bad, [](std::string_view) { return true; });
  EXPECT_FALSE(n.ok());
}

TEST_F(KbServerTest, TellTriplesAndClausesThenAsk) {
  auto ack = client_->Call({{"op", "tell"},
                            {"triples",
                             {{"knowrob:Cup900", "rdf:type", "knowrob:Cup"},
                              {"knowrob:Cup900", "knowrob:widthOfObject", 0.08}}}});
  ASSERT_TRUE(ack.ok()) << ack.status();
  EXPECT_EQ((*ack)["count"], 2);
  auto r = Ask("rdf(knowrob:'Cup900', rdf:type, C)");
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0]["C"], "http://knowrob.org/kb/knowrob.owl#Cup");
  ASSERT_TRUE(
      client_->Call({{"op", "tell"}, {"clauses", "somkb_test_fact(1). somkb_test_fact(2)."}}).ok());
  EXPECT_EQ(Ask("somkb_test_fact(X)").size(), 2u);
  auto forgot =
      client_->Call({{"op", "forget"}, {"triples", {{"knowrob:Cup900", nullptr, nullptr}}}});
  ASSERT_TRUE(forgot.ok()) << forgot.status();
  EXPECT_EQ((*forgot)["count"], 2);
  EXPECT_TRUE(Ask("rdf(knowrob:'Cup900', _, _)").empty());
  auto p = client_->Call({{"op", "perceive"},
                          {"object", "knowrob:Cup900"},
                          {"pose", {1, 0, 0, 0.5, 0, 1, 0, 1.5, 0, 0, 1, 0.9, 0, 0, 0, 1}},
                          {"time", 1700000000}});
  ASSERT_TRUE(p.ok()) << p.status();
  EXPECT_FALSE((*p)["perception"].get<std::string>().empty());
  auto stats = client_->Call({{"op", "stats"}});
  ASSERT_TRUE(stats.ok());
  EXPECT_GE((*stats)["stats"]["perceptions"].get<int>(), 1);
  EXPECT_GT((*stats)["stats"]["quads"].get<int>(), 0);
}

TEST_F(KbServerTest, ErrorsGetStableCodes) {
  Status err;
  Ask("member(X, [1,2", &err);
  EXPECT_EQ(err.message().rfind("syntax_error:", 0), 0u) << err;
  Ask("no_such_predicate_xyz(1)", &err);
  EXPECT_EQ(err.message().rfind("exception:", 0), 0u) << err;
  AskRequest loop;
  loop.query = "repeat, fail";
  loop.timeout_ms = 200;
  auto r = client_->Ask(loop, [](const ordered_json&) { return true; });
  EXPECT_EQ(r.status().message().rfind("timeout:", 0), 0u) << r.status();
  // The memory budget (16 MiB) must trip, not the time limit: the limit is
  // generous because the engine's collector slows down as the live data nears
  // the budget, and other processes may share the cores.
  Ask("numlist(1, 100000000, L)", &err, false, 120'000);
  EXPECT_EQ(err.message().rfind("resource:", 0), 0u) << err;
  EXPECT_NE(err.message().find("memory"), std::string::npos) << err;
  auto bad = client_->Call({{"op", "tell"}, {"clauses", "p(:- ."}});
  EXPECT_EQ(bad.status().message().rfind("syntax_error:", 0), 0u) << bad.status();
  auto missing = client_->Call({{"op", "load"}, {"path", dir_.Sub("missing.ttl")}});
  EXPECT_FALSE(missing.ok());
  // Still serving.
  EXPECT_EQ(Ask("X = 1").size(), 1u);
}

TEST_F(KbServerTest, ReplOverTheSocketAndLocally) {
  for (bool remote : {true, false}) {
    // "W = _": an unbound variable is not shown (swipl), locally or remotely.
    std::istringstream in("member(X,\n  [1,2,3]).\n;\n.\nY = f(a).\nW = _.\nfail.\n");
    std::ostringstream out;
    ReplOptions o;
    o.in = &in;
    o.out = &out;
    RemoteReplSession rs(server_->socket_path());
    LocalReplSession ls(kb_.get());
    ReplSession& s = remote ? static_cast<ReplSession&>(rs) : ls;
    EXPECT_EQ(RunRepl(s, o), 0);
    EXPECT_EQ(out.str(), "X = 1 ;\nX = 2 .\n\nY = f(a).\n\ntrue.\n\nfalse.\n\n")
        << (remote ? "remote" : "local");
  }
}

TEST(ReplTest, ClauseComplete) {
  EXPECT_TRUE(ClauseComplete("X = 1."));
  EXPECT_TRUE(ClauseComplete("member(X,\n [1,2]).  "));
  EXPECT_TRUE(ClauseComplete("X = 'a.b'. % comment"));
  EXPECT_FALSE(ClauseComplete("member(X,"));
  EXPECT_FALSE(ClauseComplete("X = 'a."));
  EXPECT_FALSE(ClauseComplete("X = \"end.\""));
  EXPECT_FALSE(ClauseComplete("X = 1.5"));
  EXPECT_FALSE(ClauseComplete("X =.. "));
  EXPECT_FALSE(ClauseComplete("X = a /* not yet. */"));
  EXPECT_TRUE(ClauseComplete("X = 0'a."));
}

TEST(KbServerProcessTest, KillDuringTellStormLosesNoAcknowledgedTell) {
  TempDir d;
  std::string db = d.Sub("kb.db"), sock = d.Sub("kb.sock");
  std::mt19937 rng(7);
  std::vector<std::string> acked;
  auto t_start = std::chrono::steady_clock::now();
  for (int round = 0; round < 20; ++round) {
    pid_t pid = ForkKbServer(db, sock);
    auto c = ConnectWhileAlive(sock, pid, 30);
    ASSERT_TRUE(c) << "round " << round << ": the server did not start";
    // Every tell acknowledged so far is there.
    std::set<std::string> seen;
    AskRequest a;
    a.query = "rdf(S, knowrob:somkbCrashTest, _)";
    auto n = c->Ask(a, [&](const ordered_json& s) {
      seen.insert(s["S"].get<std::string>());
      return true;
    });
    ASSERT_TRUE(n.ok()) << n.status();
    for (const auto& s : acked) ASSERT_TRUE(seen.count(s)) << "round " << round << " lost " << s;
    // The kill comes 10-80 ms after the round's first acknowledged tell, so
    // every round tests a kill amid tells however slow a durable commit is
    // here (under sanitizers on a loaded machine one can take over 10 ms).
    std::optional<std::thread> killer;
    for (int i = 0;; ++i) {
      std::string s = "http://knowrob.org/kb/knowrob.owl#Crash_" + std::to_string(round) + "_" +
                      std::to_string(i);
      json triples = json::array();
      for (int k = 0; k < 10; ++k)
        triples.push_back({s, "knowrob:somkbCrashTest", {{"literal", std::to_string(k)}}});
      auto ack = c->Call({{"op", "tell"}, {"triples", triples}});
      if (!ack.ok()) break;
      acked.push_back(s);
      if (!killer) {
        killer.emplace([pid, delay = std::uniform_int_distribution<int>(10, 80)(rng)] {
          std::this_thread::sleep_for(std::chrono::milliseconds(delay));
          kill(pid, SIGKILL);
        });
      }
    }
    ASSERT_TRUE(killer.has_value()) << "round " << round << ": no tell was acknowledged";
    killer->join();
    c.reset();
    int status = 0;
    waitpid(pid, &status, 0);
    EXPECT_TRUE(WIFSIGNALED(status)) << "round " << round;
  }
  // The last round's acknowledged tells, read back without a server.
  auto kb = reason::KnowledgeBase::Open(db);
  ASSERT_TRUE(kb.ok()) << kb.status();
  auto all = (*kb)->AskAll("aggregate_all(count, rdf(_, knowrob:somkbCrashTest, _), N)");
  ASSERT_TRUE(all.ok()) << all.status();
  ASSERT_EQ(all->size(), 1u);
  EXPECT_GE(all->at(0).bindings[0].value.integer, static_cast<int64_t>(acked.size() * 10));
  EXPECT_GE(acked.size(), 20u);  // at least one per round
  std::printf("crash test: %zu acknowledged tells over 20 kills in %.1f s\n", acked.size(),
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count());
}

}  // namespace
}  // namespace somkb::server
