// SPDX-License-Identifier: BSD-3-Clause
//
// `somkb serve`, `somkb ask` and `somkb tell` end to end: the real binary
// (SOMKB_EXE) serves a file KB; `somkb ask` must print exactly what
// `somkb query` prints on the same KB, with the same exit codes (0 solution,
// 1 none, 2 error); tells are durable; SIGTERM removes the socket.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "cli/run_somkb.h"
#include "server/test_util.h"
#include "somkb/config.h"

namespace {

using somkb::cli_testing::Outcome;
using somkb::cli_testing::RunSomkb;
using somkb::server::testing::TempDir;

class CliServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_FALSE(dir_.path().empty());
    db_ = dir_.Sub("kb.db");
    sock_ = dir_.Sub("kb.sock");
    std::ofstream ttl(dir_.Sub("small.ttl"));
    ttl << "@prefix knowrob: <http://knowrob.org/kb/knowrob.owl#> .\n"
           "@prefix xsd: <http://www.w3.org/2001/XMLSchema#> .\n"
           "knowrob:Cup1 a knowrob:Cup ; knowrob:widthOfObject \"0.08\"^^xsd:float .\n"
           "knowrob:Cup2 a knowrob:Cup ; knowrob:nameOfObject \"Tasse\"@de .\n";
    ttl.close();
    Outcome load = Somkb({"--kb", db_, "-q", "load", dir_.Sub("small.ttl")});
    ASSERT_EQ(load.code, 0) << load.err;
  }
  void TearDown() override {
    if (server_ > 0) {
      kill(server_, SIGKILL);
      waitpid(server_, nullptr, 0);
    }
  }

  Outcome Somkb(const std::vector<std::string>& args) const {
    return RunSomkb(SOMKB_EXE, args, dir_.path());
  }

  // Starts `somkb --kb kb.db serve [EXTRA]` and waits until it answers.
  void StartServer(const std::vector<std::string>& extra = {}) {
    std::vector<std::string> args = {SOMKB_EXE, "--kb", db_, "-q", "serve", "--socket", sock_};
    args.insert(args.end(), extra.begin(), extra.end());
    std::vector<char*> argv;
    for (auto& s : args) argv.push_back(s.data());
    argv.push_back(nullptr);
    server_ = fork();
    if (server_ == 0) {
      execv(SOMKB_EXE, argv.data());
      _exit(127);
    }
    ASSERT_GT(server_, 0);
    auto end = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    while (std::chrono::steady_clock::now() < end) {
      somkb::server::testing::RawConn c(sock_);
      if (c.ok()) return;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    FAIL() << "somkb serve did not listen on " << sock_ << " within 30 s";
  }

  TempDir dir_;
  std::string db_, sock_;
  pid_t server_ = -1;
};

TEST_F(CliServerTest, AskPrintsWhatQueryPrints) {
  const std::vector<std::vector<std::string>> cases = {
      {"rdf_has(C, rdf:type, knowrob:'Cup')"},
      {"rdf_has(knowrob:'Cup1', knowrob:widthOfObject, W)"},
      {"rdf_has(knowrob:'Cup2', knowrob:nameOfObject, N)"},
      {"member(X, [b, a, f(1, Y)]), Z = 2.5"},
      {"Z = 1, A = 2.0, B = f(x, [1]), C = \"s\", D = 'a b', E = _"},
      {"member(X, [1,2,3])", "--limit", "2"},
      {"rdf_has(knowrob:'Cup1', rdf:type, knowrob:'Plate')"},
      {"member(X, [1,2"},
      {"X is 1/0"},
  };
  // `somkb query` first, while no server holds the file.
  std::vector<Outcome> want;
  for (const auto& c : cases) {
    for (std::string format : {"text", "json"}) {
      std::vector<std::string> args = {"--kb", db_, "-q", "query", c[0], "--format", format};
      args.insert(args.end(), c.begin() + 1, c.end());
      want.push_back(Somkb(args));
    }
  }
  StartServer();
  size_t i = 0;
  for (const auto& c : cases) {
    for (std::string format : {"text", "json"}) {
      std::vector<std::string> args = {"ask", "--socket", sock_, c[0], "--format", format};
      args.insert(args.end(), c.begin() + 1, c.end());
      Outcome got = Somkb(args);
      const Outcome& w = want[i++];
      EXPECT_EQ(got.code, w.code) << c[0] << " " << format << ": " << got.err;
      EXPECT_EQ(got.out, w.out) << c[0] << " " << format;
      if (w.code == 2) {
        EXPECT_NE(got.err, "") << c[0];
      }
    }
  }
  // The cases cover each exit code.
  EXPECT_EQ(want[0].code, 0);
  EXPECT_EQ(want[12].code, 1);
  EXPECT_EQ(want[14].code, 2);
  EXPECT_EQ(want[16].code, 2);
  EXPECT_EQ(want[0].out,
            "C = 'http://knowrob.org/kb/knowrob.owl#Cup1' ;\n"
            "C = 'http://knowrob.org/kb/knowrob.owl#Cup2'.\n");
}

TEST_F(CliServerTest, TellIsDurableAndSigtermRemovesTheSocket) {
  StartServer({"--max-memory-mb", "16"});
  // The per-ask memory budget from the command line: resource, exit code 2.
  Outcome big = Somkb({"ask", "--socket", sock_, "numlist(1, 100000000, L)", "--timeout", "120"});
  EXPECT_EQ(big.code, 2);
  EXPECT_EQ(big.err.rfind("somkb: resource:", 0), 0u) << big.err;
  EXPECT_EQ(big.out, "");
  Outcome t =
      Somkb({"tell", "--socket", sock_, "--triple", "knowrob:Cup3", "rdf:type", "knowrob:Cup"});
  EXPECT_EQ(t.code, 0) << t.err;
  Outcome cl = Somkb({"tell", "--socket", sock_, "--clauses", "cli_told(1). cli_told(2)."});
  EXPECT_EQ(cl.code, 0) << cl.err;
  Outcome a = Somkb({"ask", "--socket", sock_, "cli_told(X)"});
  EXPECT_EQ(a.code, 0) << a.err;
  EXPECT_EQ(a.out, "X = 1 ;\nX = 2.\n");
  Outcome bad = Somkb({"tell", "--socket", sock_, "--triple", "knowrob:Cup4", "rdf:type"});
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("--triple"), std::string::npos) << bad.err;

  ASSERT_EQ(kill(server_, SIGTERM), 0);
  int status = 0;
  ASSERT_EQ(waitpid(server_, &status, 0), server_);
  server_ = -1;
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
  EXPECT_FALSE(std::filesystem::exists(sock_));
  Outcome gone = Somkb({"ask", "--socket", sock_, "true"});
  EXPECT_EQ(gone.code, 2);

  // What was acknowledged is in the file.
  Outcome q = Somkb({"--kb", db_, "-q", "query", "rdf_has(knowrob:'Cup3', rdf:type, T)"});
  EXPECT_EQ(q.code, 0) << q.err;
  EXPECT_EQ(q.out, "T = 'http://knowrob.org/kb/knowrob.owl#Cup'.\n");
  Outcome r = Somkb({"--kb", db_, "-q", "query", "cli_told(X)"});
  EXPECT_EQ(r.out, "X = 1 ;\nX = 2.\n") << r.err;
}

TEST_F(CliServerTest, TellFileSendsRdfAsTriplesAndRulesAsClauses) {
  StartServer();
  {
    std::ofstream more(dir_.Sub("more.ttl"));
    more << "@prefix knowrob: <http://knowrob.org/kb/knowrob.owl#> .\n"
            "knowrob:Cup9 a knowrob:Cup ; knowrob:widthOfObject \"0.07\" ;\n"
            "    knowrob:nameOfObject \"Becher\"@de .\n";
    std::ofstream nt(dir_.Sub("more.nt"));
    nt << "<http://knowrob.org/kb/knowrob.owl#Cup10> "
          "<http://www.w3.org/1999/02/22-rdf-syntax-ns#type> "
          "<http://knowrob.org/kb/knowrob.owl#Cup> .\n";
    std::ofstream pl(dir_.Sub("more.pl"));
    pl << "told_rule(X) :- rdf_has(X, rdf:type, knowrob:'Cup').\n";
  }
  // README's example: a Turtle file is told as its triples (3), not as clauses.
  Outcome ttl = Somkb({"tell", "--socket", sock_, "--file", dir_.Sub("more.ttl")});
  ASSERT_EQ(ttl.code, 0) << ttl.err;
  EXPECT_EQ(ttl.out, "told: 3\n");
  Outcome nt = Somkb({"tell", "--socket", sock_, "--file", dir_.Sub("more.nt"), "--graph", "S"});
  ASSERT_EQ(nt.code, 0) << nt.err;
  Outcome pl = Somkb({"tell", "--socket", sock_, "--file", dir_.Sub("more.pl")});
  ASSERT_EQ(pl.code, 0) << pl.err;
  Outcome a = Somkb({"ask", "--socket", sock_, "told_rule(X)"});
  EXPECT_EQ(a.code, 0) << a.err;
  EXPECT_NE(a.out.find("Cup9"), std::string::npos) << a.out;
  EXPECT_NE(a.out.find("Cup10"), std::string::npos) << a.out;
  Outcome lit =
      Somkb({"ask", "--socket", sock_, "rdf_has(knowrob:'Cup9', knowrob:nameOfObject, N)"});
  EXPECT_EQ(lit.out, "N = literal(lang(de, 'Becher')).\n") << lit.err;
  Outcome g = Somkb({"ask", "--socket", sock_, "rdf(knowrob:'Cup10', rdf:type, _, G)"});
  EXPECT_NE(g.out.find("graph/S"), std::string::npos) << g.out << g.err;
  // A broken RDF file is refused before anything is sent.
  {
    std::ofstream bad(dir_.Sub("bad.ttl"));
    bad << "knowrob:Cup11 a .\n";
  }
  Outcome bad = Somkb({"tell", "--socket", sock_, "--file", dir_.Sub("bad.ttl")});
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("bad.ttl"), std::string::npos) << bad.err;
}

TEST_F(CliServerTest, ImportRunsInTheServerIntoTheServedKb) {
  if (!SOMKB_HAVE_MAPPING) GTEST_SKIP() << "built without the mapping pipeline";
  const std::string cap = dir_.Sub("capture");
  Outcome sim = Somkb({"-q", "simulate", "--seed", "3", "--frames", "4", "--out", cap});
  ASSERT_EQ(sim.code, 0) << sim.err;
  StartServer();
  Outcome imp = Somkb({"import", "--socket", sock_, cap, "--name", "remote"});
  ASSERT_EQ(imp.code, 0) << imp.err;
  EXPECT_NE(imp.out.find("RgbdCapture_remote"), std::string::npos) << imp.out;
  // Recorded through the KB: the camera's views read back through reason.
  Outcome n = Somkb({"ask", "--socket", sock_,
                     "findall(D, rdf_has(D, knowrob:objectActedOn, knowrob:'Camera_remote'), Ds), "
                     "length(Ds, N), latest_detection_of_instance(knowrob:'Camera_remote', _)"});
  EXPECT_EQ(n.code, 0) << n.err;
  EXPECT_NE(n.out.find("N = 4"), std::string::npos) << n.out;
  // --kb and --socket together are refused.
  Outcome both = Somkb({"--kb", db_, "import", "--socket", sock_, cap});
  EXPECT_EQ(both.code, 2);
}

}  // namespace
