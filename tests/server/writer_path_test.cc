// SPDX-License-Identifier: BSD-3-Clause
//
// Writes never wait behind asks (issue 12): with every ask worker held by a
// long ask and more asks queued behind it, tells from other connections are
// still acknowledged, each only once the backend has made it durable.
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

}  // namespace
}  // namespace somkb::server
