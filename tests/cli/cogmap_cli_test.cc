// SPDX-License-Identifier: BSD-3-Clause
//
// `somkb cogmap simulate` then `somkb --kb DB cogmap run`: the place map is
// recorded in the KB file, and the cogmap predicates answer from `somkb
// query` on it and over a server's socket (`somkb serve` / `somkb ask`).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "cli/run_somkb.h"
#include "somkb/config.h"

namespace {

namespace fs = std::filesystem;
using somkb::cli_testing::Outcome;
using somkb::cli_testing::RunSomkb;

class CogmapCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("somkb_cogmap_cli_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    db_ = (dir_ / "kb.db").string();
  }
  void TearDown() override { fs::remove_all(dir_); }
  Outcome Somkb(const std::vector<std::string>& args) const {
    return RunSomkb(SOMKB_EXE, args, dir_);
  }
  size_t Lines(const std::string& s) const {
    size_t n = 0;
    for (char c : s) n += c == '\n';
    return n;
  }

  fs::path dir_;
  std::string db_;
};

TEST_F(CogmapCliTest, RunRecordsTheMapAndThePredicatesAnswer) {
  Outcome sim = Somkb({"-q", "cogmap", "simulate", "--seed", "6", "--rooms", "3", "--out", "run",
                       "--structure-floors", "2"});
  ASSERT_EQ(sim.code, 0) << sim.err;
  Outcome run =
      Somkb({"--kb", db_, "cogmap", "run", "run/log.carmen", "--objects", "run/detections.txt",
             "--concepts", "run/concepts.txt", "--json", "map.json", "--png", "map.png"});
  ASSERT_EQ(run.code, 0) << run.err;
  EXPECT_NE(run.err.find("recorded http://somkb.org/ontology#CognitiveMap_log.carmen"),
            std::string::npos)
      << run.err;
  EXPECT_TRUE(fs::exists(dir_ / "map.png"));

  // The corridor and three rooms, each with its category hypotheses; the
  // corridor joined to each room by one door.
  Outcome cats =
      Somkb({"--kb", db_, "query", "place_category(P, C, B), B > 0.5", "--format", "json"});
  ASSERT_EQ(cats.code, 0) << cats.err;
  EXPECT_GE(Lines(cats.out), 4u) << cats.out;
  // The rooms as the truth has them (a kitchen, two offices) and the corridor
  // a corridor: its objects alone would lead as an office (one corridor per
  // floor makes its prior small); its laser structure (long, 2 m wide) decides.
  EXPECT_NE(cats.out.find("\"C\":\"corridor\""), std::string::npos) << cats.out;
  EXPECT_NE(cats.out.find("\"C\":\"kitchen\""), std::string::npos) << cats.out;
  size_t offices = 0;
  for (size_t at = cats.out.find("\"C\":\"office\""); at != std::string::npos;
       at = cats.out.find("\"C\":\"office\"", at + 1))
    ++offices;
  EXPECT_GE(offices, 2u) << cats.out;
  Outcome corridor =
      Somkb({"--kb", db_, "query",
             "rdfs_individual_of(C, knowrob:'Corridor'), place_category(C, corridor, B)",
             "--format", "json"});
  ASSERT_EQ(corridor.code, 0) << corridor.err;
  EXPECT_EQ(Lines(corridor.out), 1u) << corridor.out;
  Outcome doors = Somkb({"--kb", db_, "query",
                         "rdfs_individual_of(C, knowrob:'Corridor'), doors_between(C, R, [D])",
                         "--format", "json"});
  ASSERT_EQ(doors.code, 0) << doors.err;
  EXPECT_EQ(Lines(doors.out), 3u) << doors.out;
  Outcome objs = Somkb({"--kb", db_, "query", "objects_in_place(P, Os), Os = [O|_], place_of(O, P)",
                        "--format", "json"});
  ASSERT_EQ(objs.code, 0) << objs.err;
  EXPECT_GE(Lines(objs.out), 4u) << objs.out;
  // The second pass revisits the rooms: recognised as the places first mapped.
  Outcome rec = Somkb({"--kb", db_, "query", "recognised_place(V, K, S), S >= 0.5"});
  EXPECT_EQ(rec.code, 0) << rec.out << rec.err;

  // Over the socket: a server on the same KB file answers the same predicates.
  const std::string socket = (dir_ / "kb.sock").string();
  const pid_t server = fork();
  ASSERT_GE(server, 0);
  if (server == 0) {
    execl(SOMKB_EXE, SOMKB_EXE, "-q", "--kb", db_.c_str(), "serve", "--socket", socket.c_str(),
          "--workers", "1", "--slow-ask-ms", "1", "--slow-ask-workers", "1",
          static_cast<char*>(nullptr));
    _exit(127);
  }
  for (int k = 0; k < 200 && !fs::exists(socket); ++k) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  Outcome ask = Somkb({"ask", "--socket", socket, "--format", "json",
                       "rdfs_individual_of(C, knowrob:'Corridor'), doors_between(C, R, [D])"});
  kill(server, SIGTERM);
  int status = 0;
  waitpid(server, &status, 0);
  ASSERT_EQ(ask.code, 0) << ask.err;
  EXPECT_EQ(ask.out, doors.out);
}

TEST_F(CogmapCliTest, RunWithABadKbPathFailsBeforeMapping) {
  Outcome run = Somkb({"--kb", "/nonexistent/dir/kb.db", "cogmap", "run", "missing.log"});
  EXPECT_EQ(run.code, 2);
  EXPECT_NE(run.err.find("/nonexistent/dir/kb.db"), std::string::npos) << run.err;
}

}  // namespace
