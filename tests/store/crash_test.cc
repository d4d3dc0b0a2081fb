// SPDX-License-Identifier: BSD-3-Clause
//
// kill -9 durability: a child process commits in a loop and reports each
// acknowledged commit on a pipe; the parent kills it at a random moment,
// reopens the file and checks that every acknowledged commit is there, whole.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <random>
#include <set>
#include <thread>

#include "somkb/store/triple_store.h"
#include "store/test_util.h"

namespace somkb::store {
namespace {

using testing::Iri;
constexpr int kTriplesPerCommit = 3;

WriteBatch BatchFor(int n) {
  WriteBatch b;
  Term g = Term::Iri(std::string(kAssertionGraph));
  for (int k = 0; k < kTriplesPerCommit; ++k)
    b.Add(Iri("obj" + std::to_string(n)), Iri("p" + std::to_string(k)), Term::Integer(n), g);
  b.PutRuleSource("last.pl", "n(" + std::to_string(n) + ").");
  return b;
}

[[noreturn]] void ChildLoop(const std::filesystem::path& db, int first, int fd) {
  auto kb = TripleStore::Open(db);
  if (!kb.ok()) _exit(3);
  for (int n = first;; ++n) {
    if (!(*kb)->Commit(BatchFor(n)).ok()) _exit(4);
    if (write(fd, &n, sizeof n) != sizeof n) _exit(5);
  }
}

TEST(CrashTest, KillNineLosesNothingAcknowledged) {
  testing::TempDir dir;
  const auto db = dir.path() / "kb.db";
  std::mt19937 rng(42);
  std::set<int> acked;
  int next = 0;
  const int kRounds = 50;
  for (int round = 0; round < kRounds; ++round) {
    int fds[2];
    ASSERT_EQ(pipe(fds), 0);
    pid_t pid = fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      close(fds[0]);
      ChildLoop(db, next, fds[1]);
    }
    close(fds[1]);
    // Wait for the first acknowledgement (opening takes a while, more so under
    // sanitizers), then kill at a random moment of the write loop.
    int first = -1;
    bool got_first = read(fds[0], &first, sizeof first) == sizeof first;
    if (got_first) {
      acked.insert(first);
      next = std::max(next, first + 1);
    }
    std::this_thread::sleep_for(std::chrono::microseconds(rng() % 60000));
    kill(pid, SIGKILL);
    int status = 0;
    waitpid(pid, &status, 0);
    ASSERT_TRUE(got_first && WIFSIGNALED(status))
        << "child exited early with " << WEXITSTATUS(status);
    int n;
    while (read(fds[0], &n, sizeof n) == sizeof n) {
      acked.insert(n);
      next = std::max(next, n + 1);
    }
    close(fds[0]);
    next += 1000;  // a commit may have landed without its acknowledgement

    auto kb = TripleStore::Open(db);
    ASSERT_TRUE(kb.ok()) << "round " << round << ": " << kb.status();
    Snapshot s = (*kb)->GetSnapshot();
    for (int a : acked) {
      auto obj = s.Lookup(Iri("obj" + std::to_string(a)));
      ASSERT_TRUE(obj) << "round " << round << ": acknowledged commit " << a << " lost";
      ASSERT_EQ(s.Count(QuadPattern{*obj, kAny, kAny, kAny}),
                static_cast<std::uint64_t>(kTriplesPerCommit))
          << "round " << round << ": commit " << a << " incomplete";
    }
    // No half commits of unacknowledged ones either.
    ASSERT_EQ(s.size() % kTriplesPerCommit, 0u);
    ASSERT_TRUE(s.RuleSource("last.pl").has_value() || acked.empty());
  }
  EXPECT_GE(acked.size(), static_cast<std::size_t>(kRounds));
}

}  // namespace
}  // namespace somkb::store
