// SPDX-License-Identifier: BSD-3-Clause
//
// Writes never wait behind asks (issue 12): with every ask worker held by a
// long ask and more asks queued behind it, tells from other connections are
// still acknowledged, each only once the backend has made it durable. And
// quick asks never wait behind slow ones: asks whose text ran slow before
// hold one of the slow slots, never every worker.
#include <gtest/gtest.h>

#include <chrono>
#include <string>
#include <thread>

#include "server/fake_backend.h"
#include "server/test_util.h"
#include "somkb/server/server.h"

namespace somkb::server {
namespace {

using nlohmann::json;
using testing::FakeBackend;
using testing::RawConn;
using testing::TempDir;

std::string TellLine(int id) {
  const std::string s = "knowrob:Cup" + std::to_string(id);
  return json{{"id", id}, {"op", "tell"}, {"triples", {{s, "rdf:type", "knowrob:Cup"}}}}.dump() +
         "\n";
}

TEST(WriterPathTest, TellsAreAcknowledgedWhileEveryWorkerRunsALongAsk) {
  TempDir dir;
  FakeBackend backend;
  ServerOptions o;
  o.socket_path = dir.Sub("kb.sock");
  o.workers = 1;
  auto server = Server::Start(&backend, o);
  ASSERT_TRUE(server.ok()) << server.status();

  // The only worker: blocked in an ask until its client goes away.
  RawConn blocker((*server)->socket_path());
  ASSERT_TRUE(blocker.Send(R"J({"id":1,"op":"ask","query":"wait_cancel","timeout_ms":60000})J"
                           "\n"));
  while (backend.waits_started.load() == 0)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  // Asks of other clients queue behind it.
  RawConn queued((*server)->socket_path());
  ASSERT_TRUE(queued.Send(R"J({"id":2,"op":"ask","query":"count(3)"})J"
                          "\n"));

  // Tells are acknowledged meanwhile, one by one, each after its change is
  // in the backend; several connections' at once; perceive too.
  RawConn writer((*server)->socket_path());
  for (int i = 0; i < 5; ++i) {
    ASSERT_TRUE(writer.Send(TellLine(10 + i)));
    auto ack = writer.Line(10000);
    ASSERT_TRUE(ack.has_value()) << "tell " << i << " not acknowledged while the worker is busy";
    EXPECT_EQ(json::parse(*ack)["done"], true) << *ack;
    EXPECT_EQ(backend.snapshot()->size(), static_cast<size_t>(i + 1));
  }
  RawConn second((*server)->socket_path());
  ASSERT_TRUE(second.Send(TellLine(20) + TellLine(21)));  // pipelined
  ASSERT_TRUE(writer.Send(
      R"J({"id":30,"op":"perceive","object":"knowrob:Cup1","pose":[1,0,0,0.5,0,1,0,0,0,0,1,0,0,0,0,1]})J"
      "\n"));
  for (int i = 0; i < 2; ++i) {
    auto ack = second.Line(10000);
    ASSERT_TRUE(ack.has_value());
    EXPECT_EQ(json::parse(*ack)["id"], 20 + i);
  }
  auto perceived = writer.Line(10000);
  ASSERT_TRUE(perceived.has_value());
  EXPECT_EQ(json::parse(*perceived)["perception"], "perception_of_knowrob:Cup1");
  EXPECT_EQ(backend.snapshot()->size(), 8u);

  // The queued ask was not served (the worker is still held), and is once
  // the long ask's client leaves.
  EXPECT_FALSE(queued.Line(50).has_value());
  blocker.Close();
  size_t solutions = 0;
  for (;;) {
    auto line = queued.Line(10000);
    ASSERT_TRUE(line.has_value());
    auto j = json::parse(*line);
    if (j.contains("done")) break;
    ++solutions;
  }
  EXPECT_EQ(solutions, 3u);
}

// Reads one ask's answer: its solutions until done (or an error line).
size_t Solutions(RawConn* c, bool* done) {
  size_t n = 0;
  *done = false;
  for (;;) {
    auto line = c->Line(10000);
    if (!line) return n;
    auto j = json::parse(*line);
    if (j.contains("done")) {
      *done = true;
      return n;
    }
    if (j.contains("error")) return n;
    ++n;
  }
}

TEST(WriterPathTest, QuickAsksFindAWorkerWhileSlowAsksHoldTheSlowSlots) {
  TempDir dir;
  FakeBackend backend;
  ServerOptions o;
  o.socket_path = dir.Sub("kb.sock");
  o.workers = 2;      // one slow slot (all workers but one)
  o.slow_ask_ms = 1;  // of CPU time
  auto server = Server::Start(&backend, o);
  ASSERT_TRUE(server.ok()) << server.status();

  // The server learns that "loop" is slow: it spins on the CPU to its deadline.
  RawConn learn((*server)->socket_path());
  ASSERT_TRUE(learn.Send(R"J({"id":1,"op":"ask","query":"loop","timeout_ms":300})J"
                         "\n"));
  auto timed_out = learn.Line(10000);
  ASSERT_TRUE(timed_out.has_value());
  EXPECT_TRUE(json::parse(*timed_out).contains("error")) << *timed_out;

  // Two more slow asks: the first takes the slot, the second waits for it
  // (without a worker), so the other worker stays free for quick asks.
  RawConn first((*server)->socket_path()), second((*server)->socket_path());
  ASSERT_TRUE(first.Send(R"J({"id":2,"op":"ask","query":"loop","timeout_ms":60000})J"
                         "\n"));
  while (backend.asks_started.load() < 2) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  ASSERT_TRUE(second.Send(R"J({"id":3,"op":"ask","query":"loop","timeout_ms":60000})J"
                          "\n"));
  RawConn quick((*server)->socket_path());
  for (int i = 0; i < 5; ++i) {
    ASSERT_TRUE(
        quick.Send(json{{"id", 10 + i}, {"op", "ask"}, {"query", "count(3)"}}.dump() + "\n"));
    bool done = false;
    EXPECT_EQ(Solutions(&quick, &done), 3u) << "quick ask " << i << " waited behind slow ones";
    ASSERT_TRUE(done);
  }
  EXPECT_EQ(backend.asks_started.load(), 2 + 5);  // the second slow ask has not started

  // Once the first slow ask's client leaves, its slot goes to the waiting one.
  first.Close();
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (backend.asks_started.load() < 8 && std::chrono::steady_clock::now() < until)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  EXPECT_EQ(backend.asks_started.load(), 8);
  second.Close();
}

}  // namespace
}  // namespace somkb::server
