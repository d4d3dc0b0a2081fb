// SPDX-License-Identifier: BSD-3-Clause
#include "somkb/server/server.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>

#include <atomic>
#include <random>
#include <set>
#include <thread>
#include <vector>

#include "server/fake_backend.h"
#include "server/test_util.h"
#include "somkb/server/client.h"

namespace somkb::server {
namespace {

using nlohmann::json;
using testing::FakeBackend;
using testing::RawConn;
using testing::TempDir;

class ServerTest : public ::testing::Test {
 protected:
  void StartServer(ServerOptions o = {}) {
    if (o.socket_path.empty()) o.socket_path = dir_.Sub("kb.sock");
    auto s = Server::Start(&backend_, o);
    ASSERT_TRUE(s.ok()) << s.status();
    server_ = std::move(s).value();
  }
  std::unique_ptr<Client> Connect() {
    auto c = Client::Connect(server_->socket_path());
    EXPECT_TRUE(c.ok()) << c.status();
    return c.ok() ? std::move(c).value() : nullptr;
  }
  uint64_t CountAsk(Client& c, const std::string& q, Status* error = nullptr) {
    AskRequest a;
    a.query = q;
    auto r = c.Ask(a, [](const nlohmann::ordered_json&) { return true; });
    if (error != nullptr) *error = r.ok() ? Status::Ok() : r.status();
    return r.ok() ? *r : 0;
  }
  TempDir dir_;
  FakeBackend backend_;
  std::unique_ptr<Server> server_;
};

TEST_F(ServerTest, AnswersAStreamedAskWithDone) {
  StartServer();
  RawConn c(server_->socket_path());
  ASSERT_TRUE(c.ok());
  ASSERT_TRUE(c.Send(R"J({"id":"a","op":"ask","query":"count(3)"})J"
                     "\n"));
  for (int i = 0; i < 3; ++i) {
    auto j = c.Json();
    ASSERT_TRUE(j);
    EXPECT_EQ((*j)["id"], "a");
    EXPECT_EQ((*j)["solution"]["X"], i);
  }
  auto done = c.Json();
  ASSERT_TRUE(done);
  EXPECT_EQ(*done, (json{{"id", "a"}, {"done", true}, {"count", 3}}));
  // limit stops early.
  ASSERT_TRUE(c.Send(R"J({"id":2,"op":"ask","query":"count(100)","limit":2})J"
                     "\n"));
  EXPECT_TRUE(c.Json());
  EXPECT_TRUE(c.Json());
  auto d2 = c.Json();
  ASSERT_TRUE(d2);
  EXPECT_EQ((*d2)["count"], 2);
}

TEST_F(ServerTest, ParallelAsksFromManyClients) {
  ServerOptions o;
  o.workers = 4;
  StartServer(o);
  std::atomic<int> bad{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < 8; ++t) {
    threads.emplace_back([&, t] {
      auto c = Client::Connect(server_->socket_path());
      if (!c.ok()) {
        ++bad;
        return;
      }
      for (int i = 0; i < 200; ++i) {
        uint64_t n = static_cast<uint64_t>((t + i) % 7);
        AskRequest a;
        a.query = "count(" + std::to_string(n) + ")";
        uint64_t seen = 0;
        auto r = (*c)->Ask(a, [&](const nlohmann::ordered_json& s) {
          if (s["X"] != seen) ++bad;
          ++seen;
          return true;
        });
        if (!r.ok() || *r != n || seen != n) ++bad;
      }
    });
  }
  for (auto& t : threads) t.join();
  EXPECT_EQ(bad.load(), 0);
  EXPECT_GE(server_->counters().requests, 1600u);
}

TEST_F(ServerTest, TellIsVisibleToOtherClientsOnceAcknowledged) {
  StartServer();
  auto writer = Connect();
  auto reader = Connect();
  for (int i = 0; i < 20; ++i) {
    std::string s = "knowrob:Cup" + std::to_string(i);
    auto ack = writer->Call(
        {{"op", "tell"},
         {"triples", {{s, "rdf:type", "knowrob:Cup"}, {s, "knowrob:in", "knowrob:Drawer1"}}}});
    ASSERT_TRUE(ack.ok()) << ack.status();
    EXPECT_EQ((*ack)["count"], 2);
    EXPECT_EQ(CountAsk(*reader, "subject(" + s + ")"), 2u);
  }
  EXPECT_EQ(CountAsk(*reader, "triples"), 40u);
  auto forgot = writer->Call({{"op", "forget"}, {"triples", {{"knowrob:Cup3", nullptr, nullptr}}}});
  ASSERT_TRUE(forgot.ok()) << forgot.status();
  EXPECT_EQ((*forgot)["count"], 2);
  EXPECT_EQ(CountAsk(*reader, "triples"), 38u);
  auto stats = reader->Call({{"op", "stats"}});
  ASSERT_TRUE(stats.ok());
  EXPECT_EQ((*stats)["stats"]["triples"], 38);
  EXPECT_GE((*stats)["stats"]["server"]["requests"].get<int>(), 40);
  auto perceive = writer->Call({{"op", "perceive"},
                                {"object", "knowrob:Cup1"},
                                {"pose", {1, 0, 0, 0.5, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}}});
  ASSERT_TRUE(perceive.ok()) << perceive.status();
  EXPECT_EQ((*perceive)["perception"], "perception_of_knowrob:Cup1");
  EXPECT_EQ((*perceive)["count"], 1);
  auto load = writer->Call({{"op", "load"}, {"path", "/nonexistent.ttl"}});
  ASSERT_FALSE(load.ok());
  EXPECT_EQ(load.status().code(), StatusCode::kNotFound);
}

TEST_F(ServerTest, AsksNeverSeeHalfATell) {
  StartServer();
  std::atomic<bool> stop{false};
  std::atomic<int> torn{0};
  std::thread reader([&] {
    auto c = Client::Connect(server_->socket_path());
    ASSERT_TRUE(c.ok());
    while (!stop.load()) {
      uint64_t n = CountAsk(**c, "subject(batch)");
      if (n % 10 != 0) ++torn;
    }
  });
  auto w = Connect();
  for (int b = 0; b < 30; ++b) {
    json triples = json::array();
    for (int i = 0; i < 10; ++i)
      triples.push_back({"batch", "p" + std::to_string(i), "o" + std::to_string(b)});
    ASSERT_TRUE(w->Call({{"op", "tell"}, {"triples", triples}}).ok());
  }
  stop = true;
  reader.join();
  EXPECT_EQ(torn.load(), 0);
}

TEST_F(ServerTest, BadRequestsGetStableCodesAndOthersAreServed) {
  StartServer();
  RawConn bad(server_->socket_path());
  ASSERT_TRUE(bad.ok());
  auto good = Connect();
  struct Case {
    std::string line;
    json id;
    std::string code;
  } cases[] = {
      {"{not json", nullptr, "bad_json"},
      {R"J({"id":1,"op":"fly"})J", 1, "unknown_op"},
      {R"J({"id":2,"op":"ask","query":["p"]})J", 2, "bad_field"},
      {R"J({"op":"ask","query":"count(1)"})J", nullptr, "bad_field"},
      {R"J({"id":3,"op":"ask","query":"p(X"})J", 3, "syntax_error"},
      {R"J({"id":4,"op":"tell","clauses":":- oops"})J", 4, "syntax_error"},
      {R"J({"id":5,"op":"tell","triples":[[1,2,3]]})J", 5, "bad_field"},
  };
  for (const auto& c : cases) {
    ASSERT_TRUE(bad.Send(c.line + "\n"));
    auto j = bad.Json();
    ASSERT_TRUE(j) << c.line;
    EXPECT_EQ((*j)["id"], c.id) << c.line;
    EXPECT_EQ((*j)["error"]["code"], c.code) << c.line << " -> " << j->dump();
    EXPECT_FALSE((*j)["error"]["message"].get<std::string>().empty());
    EXPECT_EQ(CountAsk(*good, "count(2)"), 2u);
  }
  // The same connection still works after all that.
  ASSERT_TRUE(bad.Send(R"J({"id":9,"op":"ask","query":"count(1)"})J"
                       "\n"));
  EXPECT_EQ((*bad.Json())["solution"]["X"], 0);
  EXPECT_EQ((*bad.Json())["done"], true);
}

TEST_F(ServerTest, OversizedLineClosesOnlyThatConnection) {
  ServerOptions o;
  o.max_line_bytes = 1 << 20;
  StartServer(o);
  auto good = Connect();
  RawConn big(server_->socket_path());
  ASSERT_TRUE(big.ok());
  std::string chunk(1 << 16, 'x');
  std::thread sender([&] {
    // 100 MB without a newline; the server gives up long before.
    for (int i = 0; i < 1600; ++i)
      if (!big.Send(chunk)) break;
  });
  auto j = big.Json(20000);
  ASSERT_TRUE(j);
  EXPECT_EQ((*j)["error"]["code"], "too_large");
  EXPECT_TRUE(big.ClosedByPeer());
  sender.join();
  EXPECT_EQ(CountAsk(*good, "count(3)"), 3u);
  EXPECT_EQ(server_->counters().lines_too_large, 1u);
}

TEST_F(ServerTest, DefaultLimitRejectsA100MegabyteLine) {
  StartServer();
  RawConn big(server_->socket_path());
  std::string chunk(1 << 20, 'y');
  std::thread sender([&] {
    big.Send(R"J({"id":1,"op":"ask","query":")J");
    for (int i = 0; i < 100; ++i)
      if (!big.Send(chunk)) break;
  });
  auto j = big.Json(30000);
  ASSERT_TRUE(j);
  EXPECT_EQ((*j)["error"]["code"], "too_large");
  sender.join();
  auto good = Connect();
  EXPECT_EQ(CountAsk(*good, "count(1)"), 1u);
}

TEST_F(ServerTest, LoopingQueryTimesOutAndFreesItsWorker) {
  ServerOptions o;
  o.workers = 2;
  StartServer(o);
  std::vector<std::thread> loops;
  std::atomic<int> timeouts{0};
  auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < 4; ++i) {
    loops.emplace_back([&] {
      auto c = Client::Connect(server_->socket_path());
      AskRequest a;
      a.query = "loop";
      a.timeout_ms = 200;
      auto r = (*c)->Ask(a, [](const nlohmann::ordered_json&) { return true; });
      if (!r.ok() && r.status().code() == StatusCode::kDeadlineExceeded &&
          r.status().message().rfind("timeout:", 0) == 0)
        ++timeouts;
    });
  }
  for (auto& t : loops) t.join();
  EXPECT_EQ(timeouts.load(), 4);
  // Two workers, four 200 ms loops: about 400 ms, not forever.
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(5));
  auto c = Connect();
  EXPECT_EQ(CountAsk(*c, "count(2)"), 2u);
}

TEST_F(ServerTest, AllocatingQueryGetsResourceError) {
  StartServer();
  auto c = Connect();
  Status err;
  CountAsk(*c, "alloc", &err);
  EXPECT_EQ(err.code(), StatusCode::kResourceExhausted) << err;
  EXPECT_EQ(err.message().rfind("resource:", 0), 0u) << err;
  EXPECT_EQ(CountAsk(*c, "count(1)"), 1u);
}

TEST_F(ServerTest, TimeoutIsCappedByTheServer) {
  ServerOptions o;
  o.max_timeout_ms = 150;
  StartServer(o);
  auto c = Connect();
  AskRequest a;
  a.query = "loop";
  a.timeout_ms = 3'600'000;
  auto t0 = std::chrono::steady_clock::now();
  auto r = c->Ask(a, [](const nlohmann::ordered_json&) { return true; });
  EXPECT_EQ(r.status().code(), StatusCode::kDeadlineExceeded);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(3));
}

TEST_F(ServerTest, DisconnectMidAnswerCancelsTheQuery) {
  ServerOptions o;
  o.workers = 1;
  StartServer(o);
  {
    RawConn c(server_->socket_path());
    ASSERT_TRUE(c.Send(R"J({"id":1,"op":"ask","query":"wait_cancel","timeout_ms":60000})J"
                       "\n"));
    // Close only once the cursor is blocked in Next(): a close between the
    // ask's start and its first Next() is cancelled by the server without
    // the backend seeing it (right, but not what this test observes).
    while (backend_.waits_started.load() == 0)
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }  // closed mid-answer
  auto end = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (backend_.cancels_seen.load() == 0 && std::chrono::steady_clock::now() < end)
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  EXPECT_EQ(backend_.cancels_seen.load(), 1);
  // The only worker is free again.
  auto c = Connect();
  EXPECT_EQ(CountAsk(*c, "count(1)"), 1u);
  // A huge answer abandoned half way is cancelled too.
  {
    RawConn r(server_->socket_path());
    ASSERT_TRUE(r.Send(R"J({"id":2,"op":"ask","query":"count(100000000)"})J"
                       "\n"));
    ASSERT_TRUE(r.Line());
  }
  end = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (server_->counters().asks_cancelled < 2 && std::chrono::steady_clock::now() < end)
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  EXPECT_EQ(server_->counters().asks_cancelled, 2u);
  EXPECT_EQ(CountAsk(*c, "count(1)"), 1u);
}

TEST_F(ServerTest, SlowReaderDoesNotStallOthers) {
  ServerOptions o;
  o.workers = 1;  // a parked ask must give its worker back
  o.max_output_bytes = 64 << 10;
  StartServer(o);
  RawConn slow(server_->socket_path());
  ASSERT_TRUE(slow.Send(R"J({"id":1,"op":"ask","query":"count(300000)","timeout_ms":60000})J"
                        "\n"));
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  auto c = Connect();
  auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < 50; ++i) EXPECT_EQ(CountAsk(*c, "count(5)"), 5u);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(5));
  // The slow reader still gets its whole answer, in order, when it reads.
  uint64_t n = 0;
  for (;;) {
    auto l = slow.Line(20000);
    ASSERT_TRUE(l) << "after " << n << " lines";
    ASSERT_EQ(l->find("\"error\""), std::string::npos) << *l;
    if (l->find("\"done\"") != std::string::npos) {
      EXPECT_EQ(json::parse(*l)["count"], 300000);
      break;
    }
    ++n;
  }
  EXPECT_EQ(n, 300000u);
}

TEST_F(ServerTest, StuckReaderIsDroppedAfterStallTimeout) {
  ServerOptions o;
  o.max_output_bytes = 64 << 10;
  o.write_stall_timeout = std::chrono::milliseconds(300);
  StartServer(o);
  RawConn stuck(server_->socket_path());
  ASSERT_TRUE(stuck.Send(R"J({"id":1,"op":"ask","query":"count(100000000)"})J"
                         "\n"));
  while (backend_.asks_started.load() == 0)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  EXPECT_EQ(server_->counters().open_connections, 1u);
  auto t0 = std::chrono::steady_clock::now();
  auto end = t0 + std::chrono::seconds(10);
  while (server_->counters().open_connections > 0 && std::chrono::steady_clock::now() < end)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  EXPECT_EQ(server_->counters().open_connections, 0u);
  EXPECT_GE(std::chrono::steady_clock::now() - t0, std::chrono::milliseconds(250));
  EXPECT_EQ(server_->counters().asks_cancelled, 1u);
}

TEST_F(ServerTest, PipelinedRequestsAreAnsweredInOrder) {
  StartServer();
  RawConn c(server_->socket_path());
  std::string batch;
  for (int i = 0; i < 500; ++i)
    batch += "{\"id\":" + std::to_string(i) +
             R"J(,"op":"ask","query":"count(1)"})J"
             "\n";
  std::thread sender([&] { c.Send(batch); });
  for (int i = 0; i < 500; ++i) {
    auto s = c.Json();
    ASSERT_TRUE(s);
    EXPECT_EQ((*s)["id"], i);
    auto d = c.Json();
    ASSERT_TRUE(d);
    EXPECT_EQ((*d)["id"], i);
    EXPECT_EQ((*d)["done"], true);
  }
  sender.join();
}

TEST_F(ServerTest, HalfClosedClientStillGetsItsAnswers) {
  StartServer();
  RawConn c(server_->socket_path());
  ASSERT_TRUE(c.Send(R"J({"id":1,"op":"ask","query":"slow(50)"})J"
                     "\n"));
  shutdown(c.fd(), SHUT_WR);
  auto s = c.Json();
  ASSERT_TRUE(s);
  EXPECT_EQ((*s)["solution"]["X"], "done");
  EXPECT_EQ((*c.Json())["done"], true);
  EXPECT_TRUE(c.ClosedByPeer());
}

TEST_F(ServerTest, SocketIsPrivate) {
  StartServer();
  struct stat st {};
  ASSERT_EQ(stat(server_->socket_path().c_str(), &st), 0);
  EXPECT_TRUE(S_ISSOCK(st.st_mode));
  EXPECT_EQ(st.st_mode & 0777, 0600u);
}

TEST(ServerSecurityTest, RefusesWorldWritableDirectoryUnlessSticky) {
  TempDir d;
  std::string open_dir = d.Sub("open");
  ASSERT_EQ(mkdir(open_dir.c_str(), 0700), 0);
  ASSERT_EQ(chmod(open_dir.c_str(), 0777), 0);
  FakeBackend b;
  ServerOptions o;
  o.socket_path = open_dir + "/kb.sock";
  auto s = Server::Start(&b, o);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.status().code(), StatusCode::kPermissionDenied);
  EXPECT_NE(s.status().message().find("world-writable"), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(o.socket_path));
  ASSERT_EQ(chmod(open_dir.c_str(), 01777), 0);
  auto s2 = Server::Start(&b, o);
  EXPECT_TRUE(s2.ok()) << s2.status();
}

TEST(ServerSecurityTest, RefusesOtherUidsUnlessAllowed) {
  if (geteuid() != 0) GTEST_SKIP() << "needs root to connect as another uid";
  for (bool allow : {false, true}) {
    TempDir d;
    ASSERT_EQ(chmod(d.path().c_str(), 0755), 0);
    FakeBackend b;
    ServerOptions o;
    o.socket_path = d.Sub("kb.sock");
    o.allow_other_uids = allow;
    auto s = Server::Start(&b, o);
    ASSERT_TRUE(s.ok()) << s.status();
    // Open the file mode so the peer-credential check is what decides.
    ASSERT_EQ(chmod(o.socket_path.c_str(), 0666), 0);
    pid_t pid = fork();
    if (pid == 0) {
      if (setgid(65534) != 0 || setuid(65534) != 0) _exit(10);
      int fd = socket(AF_UNIX, SOCK_STREAM, 0);
      sockaddr_un addr{};
      addr.sun_family = AF_UNIX;
      std::strncpy(addr.sun_path, o.socket_path.c_str(), sizeof addr.sun_path - 1);
      if (connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) _exit(11);
      const char req[] = "{\"id\":1,\"op\":\"ask\",\"query\":\"count(1)\"}\n";
      // The refusal may close the socket before the request is sent.
      (void)!send(fd, req, sizeof req - 1, MSG_NOSIGNAL);
      char buf[4096];
      size_t got = 0;
      ssize_t n;
      while (got < sizeof buf - 1 && (n = recv(fd, buf + got, sizeof buf - 1 - got, 0)) > 0) {
        got += static_cast<size_t>(n);
        buf[got] = 0;
        if (std::strstr(buf, "\"done\"") || std::strstr(buf, "permission_denied")) break;
      }
      buf[got] = 0;
      if (std::strstr(buf, "permission_denied")) _exit(1);
      if (std::strstr(buf, "\"done\"")) _exit(0);
      _exit(13);
    }
    int status = 0;
    ASSERT_EQ(waitpid(pid, &status, 0), pid);
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), allow ? 0 : 1) << "allow=" << allow;
    EXPECT_EQ((*s)->counters().connections_refused, allow ? 0u : 1u);
  }
}

TEST(ServerSocketFileTest, StaleSocketIsReplacedLiveOneIsNot) {
  TempDir d;
  std::string path = d.Sub("kb.sock");
  {
    // A crashed server leaves a socket file nobody listens on.
    int fd = socket(AF_UNIX, SOCK_STREAM, 0);
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    std::strncpy(addr.sun_path, path.c_str(), sizeof addr.sun_path - 1);
    ASSERT_EQ(bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
    close(fd);
  }
  ASSERT_TRUE(std::filesystem::exists(path));
  FakeBackend b;
  ServerOptions o;
  o.socket_path = path;
  auto first = Server::Start(&b, o);
  ASSERT_TRUE(first.ok()) << first.status();
  auto second = Server::Start(&b, o);
  ASSERT_FALSE(second.ok());
  EXPECT_EQ(second.status().code(), StatusCode::kAlreadyExists);
  EXPECT_NE(second.status().message().find("another somkb server"), std::string::npos);
  // The first still serves.
  auto c = Client::Connect(path);
  ASSERT_TRUE(c.ok());
  AskRequest a;
  a.query = "count(2)";
  EXPECT_EQ((*c)->Ask(a, [](const nlohmann::ordered_json&) { return true; }).value_or(0), 2u);
  (*first)->RequestStop();
  EXPECT_TRUE((*first)->Wait().ok());
  EXPECT_FALSE(std::filesystem::exists(path));
  EXPECT_FALSE(std::filesystem::exists(path + ".lock"));
}

TEST(ServerSocketFileTest, RefusesToReplaceARegularFile) {
  TempDir d;
  std::string path = d.Sub("kb.sock");
  { std::ofstream(path) << "precious"; }
  FakeBackend b;
  ServerOptions o;
  o.socket_path = path;
  auto s = Server::Start(&b, o);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.status().message().find("not a socket"), std::string::npos);
  std::ifstream in(path);
  std::string text;
  in >> text;
  EXPECT_EQ(text, "precious");
}

// Runs a server on `path` with a journaled FakeBackend in a child process
// (stopped by SIGTERM, or killed). Call with no threads running.
pid_t ForkServer(const std::string& path, const std::string& journal) {
  pid_t pid = fork();
  if (pid != 0) return pid;
  FakeBackend b(journal);
  ServerOptions o;
  o.socket_path = path;
  o.workers = 2;
  auto s = Server::Start(&b, o);
  if (!s.ok()) _exit(3);
  Server::InstallSignalHandlers(s->get());
  Status st = (*s)->Wait();
  _exit(st.ok() ? 0 : 4);
}

std::unique_ptr<Client> ConnectRetry(const std::string& path) {
  auto end = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (std::chrono::steady_clock::now() < end) {
    auto c = Client::Connect(path);
    if (c.ok()) return std::move(c).value();
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return nullptr;
}

TEST(ServerProcessTest, SigtermFinishesInFlightAndRemovesSocket) {
  TempDir d;
  std::string path = d.Sub("kb.sock");
  pid_t pid = ForkServer(path, "");
  auto c = ConnectRetry(path);
  ASSERT_TRUE(c);
  ASSERT_TRUE(c->SendRaw(R"J({"id":1,"op":"ask","query":"slow(300)"})J"
                         "\n")
                  .ok());
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ASSERT_EQ(kill(pid, SIGTERM), 0);
  auto sol = c->ReadReply();
  ASSERT_TRUE(sol.ok()) << sol.status();
  EXPECT_EQ((*sol)["solution"]["X"], "done");
  auto done = c->ReadReply();
  ASSERT_TRUE(done.ok());
  EXPECT_EQ((*done)["done"], true);
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
  EXPECT_FALSE(std::filesystem::exists(path));
  EXPECT_FALSE(Client::Connect(path).ok());
}

TEST(ServerProcessTest, KillDuringTellStormLosesNoAcknowledgedTell) {
  TempDir d;
  std::string path = d.Sub("kb.sock");
  std::string journal = d.Sub("journal");
  std::mt19937 rng(42);
  std::set<std::string> acked;
  for (int round = 0; round < 20; ++round) {
    pid_t pid = ForkServer(path, journal);
    {
      auto c = ConnectRetry(path);
      ASSERT_TRUE(c) << "round " << round;
      // Everything acknowledged before is there after the restart.
      std::set<std::string> seen;
      AskRequest a;
      a.query = "triples";
      auto n = c->Ask(a, [&](const nlohmann::ordered_json& s) {
        seen.insert(s["S"].get<std::string>());
        return true;
      });
      ASSERT_TRUE(n.ok()) << n.status();
      for (const auto& s : acked)
        ASSERT_TRUE(seen.count(s)) << "lost acknowledged tell " << s << " in round " << round;
      // A storm of tells, killed at a random moment.
      std::atomic<bool> done{false};
      std::thread killer([&, delay = std::uniform_int_distribution<int>(5, 60)(rng)] {
        std::this_thread::sleep_for(std::chrono::milliseconds(delay));
        kill(pid, SIGKILL);
        done = true;
      });
      for (int i = 0;; ++i) {
        std::string s = "r" + std::to_string(round) + "_" + std::to_string(i);
        auto ack = c->Call({{"op", "tell"}, {"triples", {{s, "p", "o"}}}});
        if (!ack.ok()) break;
        acked.insert(s);
      }
      killer.join();
    }
    int status = 0;
    waitpid(pid, &status, 0);
    EXPECT_TRUE(WIFSIGNALED(status));
  }
  EXPECT_GT(acked.size(), 20u);
  // Final check after the last kill.
  pid_t pid = ForkServer(path, journal);
  auto c = ConnectRetry(path);
  ASSERT_TRUE(c);
  std::set<std::string> seen;
  AskRequest a;
  a.query = "triples";
  ASSERT_TRUE(c->Ask(a, [&](const nlohmann::ordered_json& s) {
                 seen.insert(s["S"].get<std::string>());
                 return true;
               }).ok());
  for (const auto& s : acked) EXPECT_TRUE(seen.count(s)) << s;
  kill(pid, SIGTERM);
  waitpid(pid, nullptr, 0);
}

}  // namespace
}  // namespace somkb::server
