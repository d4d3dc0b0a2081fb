// SPDX-License-Identifier: BSD-3-Clause
//
// Faults (issue 13 item 5, the short versions of tools' server_faults
// driver): a full disk (the server process may write files no larger than
// a limit, RLIMIT_FSIZE: writes past it fail as on a full disk) gives tells
// an error reply while asks go on and nothing acknowledged is lost; kill -9
// during 8 concurrent tell streams loses no acknowledged tell; a truncated
// or corrupted .db and one of a newer schema give an error naming the file.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <random>
#include <set>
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
using testing::ConnectWhileAlive;
using testing::ForkKbServer;
using testing::TempDir;
namespace fs = std::filesystem;

json Triples(const std::string& subject, int n) {
  json t = json::array();
  for (int k = 0; k < n; ++k)
    t.push_back({subject, "knowrob:somkbFaultTest", {{"literal", std::to_string(k)}}});
  return t;
}

int64_t CountFaultTriples(Client& c) {
  AskRequest a;
  a.query = "aggregate_all(count, rdf(_, knowrob:somkbFaultTest, _), N)";
  int64_t n = -1;
  auto r = c.Ask(a, [&](const ordered_json& s) {
    n = s["N"].get<int64_t>();
    return true;
  });
  return r.ok() ? n : -1;
}

int64_t CountInFile(const std::string& db) {
  auto kb = reason::KnowledgeBase::Open(db);
  if (!kb.ok()) return -1;
  auto all = (*kb)->AskAll("aggregate_all(count, rdf(_, knowrob:somkbFaultTest, _), N)");
  if (!all.ok() || all->size() != 1) return -1;
  return all->at(0).bindings[0].value.integer;
}

TEST(FaultsTest, FullDiskRefusesTellsKeepsAsksAndLosesNothingAcknowledged) {
  TempDir d;
  const std::string db = d.Sub("kb.db"), sock = d.Sub("kb.sock");
  ASSERT_TRUE(reason::KnowledgeBase::Open(db).ok());  // created with the ontology
  // Room for a few hundred KiB of tells in the write-ahead log and the file.
  const uint64_t limit = fs::file_size(db) + (256u << 10);
  pid_t pid = ForkKbServer(db, sock, limit);
  auto c = ConnectWhileAlive(sock, pid);
  ASSERT_TRUE(c) << "the server did not start";
  int acked = 0;
  Status refused;
  for (int i = 0; i < 5000; ++i) {
    auto ack = c->Call(
        {{"op", "tell"},
         {"triples", Triples("http://knowrob.org/kb/knowrob.owl#Fault_" + std::to_string(i), 50)}});
    if (!ack.ok()) {
      refused = ack.status();
      break;
    }
    ++acked;
  }
  ASSERT_FALSE(refused.ok()) << "5000 tells fit under the file size limit";
  EXPECT_TRUE(refused.message().rfind("resource:", 0) == 0 ||
              refused.message().rfind("io_error:", 0) == 0)
      << refused;
  EXPECT_GT(acked, 0);
  // Asks go on, and see exactly the acknowledged tells.
  EXPECT_EQ(CountFaultTriples(*c), int64_t{acked} * 50);
  // A further tell is refused again (or, if the log was checkpointed, may fit).
  auto again = c->Call({{"op", "tell"}, {"triples", Triples("knowrob:FaultAgain", 50)}});
  EXPECT_EQ(CountFaultTriples(*c), int64_t{acked + (again.ok() ? 1 : 0)} * 50);
  const int64_t want = int64_t{acked + (again.ok() ? 1 : 0)} * 50;
  c.reset();
  kill(pid, SIGKILL);
  waitpid(pid, nullptr, 0);
  // Restarted without the limit: the KB opens with every acknowledged tell.
  EXPECT_EQ(CountInFile(db), want);
  std::printf("full disk: %d tells of 50 triples acknowledged, then: %s\n", acked,
              refused.message().c_str());
}

// 8 client threads tell at once; the server is killed at a random moment
// after the first acknowledgement. After each restart every acknowledged
// tell is there.
TEST(FaultsTest, KillDuringEightTellStreamsLosesNoAcknowledgedTell) {
  TempDir d;
  const std::string db = d.Sub("kb.db"), sock = d.Sub("kb.sock");
  std::mt19937 rng(13);
  std::mutex mu;
  std::vector<std::string> acked;
  constexpr int kRounds = 3, kStreams = 8;
  for (int round = 0; round < kRounds; ++round) {
    pid_t pid = ForkKbServer(db, sock);
    {
      auto probe = ConnectWhileAlive(sock, pid);
      ASSERT_TRUE(probe) << "round " << round << ": the server did not start";
      std::set<std::string> seen;
      AskRequest a;
      a.query = "rdf(S, knowrob:somkbFaultTest, _)";
      auto n = probe->Ask(a, [&](const ordered_json& s) {
        seen.insert(s["S"].get<std::string>());
        return true;
      });
      ASSERT_TRUE(n.ok()) << n.status();
      for (const auto& s : acked) ASSERT_TRUE(seen.count(s)) << "round " << round << " lost " << s;
    }
    std::atomic<bool> first{false};
    std::vector<std::thread> streams;
    for (int k = 0; k < kStreams; ++k) {
      streams.emplace_back([&, k] {
        auto c = ConnectWhileAlive(sock, pid);
        if (!c) return;
        for (int i = 0;; ++i) {
          const std::string s = "http://knowrob.org/kb/knowrob.owl#Kill_" + std::to_string(round) +
                                "_" + std::to_string(k) + "_" + std::to_string(i);
          auto ack = c->Call({{"op", "tell"}, {"triples", Triples(s, 5)}});
          if (!ack.ok()) return;
          std::lock_guard<std::mutex> lock(mu);
          acked.push_back(s);
          first.store(true);
        }
      });
    }
    const int delay = std::uniform_int_distribution<int>(20, 120)(rng);
    while (!first.load()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    std::this_thread::sleep_for(std::chrono::milliseconds(delay));
    kill(pid, SIGKILL);
    for (auto& t : streams) t.join();
    int status = 0;
    waitpid(pid, &status, 0);
    EXPECT_TRUE(WIFSIGNALED(status)) << "round " << round;
  }
  EXPECT_GE(CountInFile(db), static_cast<int64_t>(acked.size()) * 5);
  std::printf("kill -9: %d rounds of %d tell streams, %zu acknowledged tells, none lost\n", kRounds,
              kStreams, acked.size());
}

void WriteBytes(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << bytes;
}

std::string ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

TEST(FaultsTest, DamagedOrNewerDbFilesGiveAnErrorNamingTheFile) {
  TempDir d;
  const std::string good = d.Sub("good.db");
  {
    auto kb = reason::KnowledgeBase::Open(good);
    ASSERT_TRUE(kb.ok()) << kb.status();
    ASSERT_TRUE((*kb)->TellRdf("<http://x.example/a> <http://x.example/p> \"1\" .").ok());
  }
  const std::string bytes = ReadBytes(good);
  ASSERT_GT(bytes.size(), 8192u);
  struct Case {
    const char* name;
    std::string content;
  };
  std::string garbage_header = bytes;
  for (size_t i = 0; i < 100; ++i) garbage_header[i] = static_cast<char>('A' + i % 26);
  std::string garbage_pages = bytes;
  for (size_t i = 4096; i < garbage_pages.size(); ++i)
    garbage_pages[i] = static_cast<char>((i * 7919) & 0xff);
  const Case cases[] = {
      {"truncated.db", bytes.substr(0, bytes.size() / 2)},
      {"header.db", garbage_header},
      {"pages.db", garbage_pages},
      {"tiny.db", bytes.substr(0, 50)},
      {"text.db", "this is not a database\n"},
  };
  for (const Case& k : cases) {
    SCOPED_TRACE(k.name);
    const std::string path = d.Sub(k.name);
    WriteBytes(path, k.content);
    auto kb = reason::KnowledgeBase::Open(path);
    ASSERT_FALSE(kb.ok()) << "a damaged file opened";
    EXPECT_NE(kb.status().message().find(path), std::string::npos) << kb.status();
  }
  // A newer schema: the version in the file's meta table is not ours.
  if (std::system("command -v sqlite3 >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "sqlite3 (the command) is missing: tools/bootstrap installs it";
  const std::string newer = d.Sub("newer.db");
  fs::copy_file(good, newer);
  const std::string cmd =
      "sqlite3 '" + newer + "' \"INSERT OR REPLACE INTO meta VALUES('somkb.schema_version','99')\"";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  auto kb = reason::KnowledgeBase::Open(newer);
  ASSERT_FALSE(kb.ok());
  EXPECT_NE(kb.status().message().find(newer), std::string::npos) << kb.status();
  EXPECT_NE(kb.status().message().find("schema version 99"), std::string::npos) << kb.status();
}

}  // namespace
}  // namespace somkb::server
