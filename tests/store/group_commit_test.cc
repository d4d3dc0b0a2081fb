// SPDX-License-Identifier: BSD-3-Clause
//
// Group commit (issue 12): concurrent commits share one sync, each is
// acknowledged only once its data is in the database file, readers see a
// commit only once it is durable, a failed sync fails what was staged on top
// of it, and WAL checkpoints run in the background.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include "somkb/store/triple_store.h"
#include "store/test_util.h"

namespace somkb::store {
namespace {

using testing::Iri;
using testing::TempDir;

const Term kA = Term::Iri(std::string(kAssertionGraph));

// Whether a fresh SQLite connection (what a process opening the file after a
// crash would read) finds a quad whose subject is http://example.org/LOCAL.
bool InFile(const std::filesystem::path& db, const std::string& local) {
  sqlite3* c = nullptr;
  bool found = false;
  if (sqlite3_open_v2(db.c_str(), &c, SQLITE_OPEN_READONLY, nullptr) == SQLITE_OK) {
    sqlite3_busy_timeout(c, 5000);
    sqlite3_stmt* s = nullptr;
    const std::string iri = "http://example.org/" + local;
    if (sqlite3_prepare_v2(c,
                           "SELECT count(*) FROM quads q JOIN terms t ON q.s = t.id "
                           "WHERE t.value = ?",
                           -1, &s, nullptr) == SQLITE_OK) {
      sqlite3_bind_blob(s, 1, iri.data(), static_cast<int>(iri.size()), SQLITE_STATIC);
      found = sqlite3_step(s) == SQLITE_ROW && sqlite3_column_int(s, 0) == 1;
    }
    sqlite3_finalize(s);
  }
  sqlite3_close_v2(c);
  return found;
}

Quad QuadOf(const Snapshot& snap, const std::string& s, const std::string& o) {
  Quad q;
  q.s = snap.LookupIri("http://example.org/" + s).value_or(0);
  q.p = snap.LookupIri("http://example.org/p").value_or(0);
  q.o = snap.LookupIri("http://example.org/" + o).value_or(0);
  q.g = snap.LookupIri(kAssertionGraph).value_or(0);
  return q;
}

TEST(GroupCommitTest, ConcurrentCommitsAreInTheFileWhenAcknowledged) {
  TempDir dir;
  const auto db = dir.path() / "kb.db";
  constexpr int kThreads = 6, kEach = 12;
  {
    auto kb = TripleStore::Open(db);
    ASSERT_TRUE(kb.ok()) << kb.status();
    std::vector<std::thread> threads;
    std::atomic<int> bad{0};
    for (int t = 0; t < kThreads; ++t) {
      threads.emplace_back([&, t] {
        for (int i = 0; i < kEach; ++i) {
          const std::string s = "s" + std::to_string(t) + "_" + std::to_string(i);
          WriteBatch b;
          b.Add(Iri(s), Iri("p"), Iri("o"), kA);
          if (!(*kb)->Commit(b).ok()) ++bad;
          // Acknowledged: on disk, and visible to readers.
          if (!InFile(db, s)) ++bad;
          Snapshot snap = (*kb)->GetSnapshot();
          if (!snap.Contains(QuadOf(snap, s, "o"))) ++bad;
        }
      });
    }
    for (auto& th : threads) th.join();
    EXPECT_EQ(bad.load(), 0);
    StoreStats st = (*kb)->Stats();
    EXPECT_EQ(st.commits, static_cast<std::uint64_t>(kThreads * kEach));
    EXPECT_GE(st.syncs, 1u);
    EXPECT_LE(st.syncs, st.commits);
    EXPECT_EQ((*kb)->GetSnapshot().size(), static_cast<std::uint64_t>(kThreads * kEach));
  }
  auto again = TripleStore::Open(db);
  ASSERT_TRUE(again.ok()) << again.status();
  EXPECT_EQ((*again)->GetSnapshot().size(), static_cast<std::uint64_t>(kThreads * kEach));
}

TEST(GroupCommitTest, StagedCommitsShareOneSyncAndAreHiddenUntilThen) {
  TempDir dir;
  const auto db = dir.path() / "kb.db";
  auto kb = TripleStore::Open(db);
  ASSERT_TRUE(kb.ok()) << kb.status();
  WriteBatch first;
  first.Add(Iri("x"), Iri("p"), Iri("o"), kA);
  first.Add(Iri("keep"), Iri("p"), Iri("o"), kA);
  ASSERT_TRUE((*kb)->Commit(first).ok());
  const std::uint64_t v0 = (*kb)->GetSnapshot().version();
  const std::uint64_t syncs0 = (*kb)->Stats().syncs;

  // Three commits staged, each on top of the one before: x goes, y comes,
  // z comes and goes.
  WriteBatch a, b, c;
  a.Remove(Iri("x"), Iri("p"), Iri("o"), kA);
  a.Add(Iri("z"), Iri("p"), Iri("o"), kA);
  b.Add(Iri("y"), Iri("p"), Iri("o"), kA);
  c.Remove(Iri("z"), Iri("p"), Iri("o"), kA);
  auto ta = (*kb)->Stage(a);
  auto tb = (*kb)->Stage(b);
  auto tc = (*kb)->Stage(c);
  ASSERT_TRUE(ta.ok() && tb.ok() && tc.ok());
  EXPECT_EQ((*kb)->GetSnapshot().version(), v0);
  EXPECT_EQ((*kb)->GetLatestSnapshot().version(), v0 + 3);
  EXPECT_EQ((*kb)->GetSnapshot().size(), 2u);  // readers: not yet durable
  EXPECT_FALSE(InFile(db, "y"));

  ASSERT_TRUE((*kb)->AwaitDurable(*tc).ok());  // the last one's sync covers all three
  EXPECT_TRUE((*kb)->AwaitDurable(*ta).ok());
  EXPECT_TRUE((*kb)->AwaitDurable(*tb).ok());
  EXPECT_EQ((*kb)->Stats().syncs, syncs0 + 1);
  EXPECT_TRUE(InFile(db, "y"));
  EXPECT_FALSE(InFile(db, "x"));
  EXPECT_FALSE(InFile(db, "z"));

  Snapshot snap = (*kb)->GetSnapshot();
  EXPECT_EQ(snap.version(), v0 + 3);
  EXPECT_EQ(snap.size(), 2u);  // keep, y
  const CommitDelta* d = snap.delta();
  ASSERT_NE(d, nullptr);
  EXPECT_EQ(d->base_version, v0);
  // The group's net changes: y added, x removed; z neither.
  ASSERT_EQ(d->added.size(), 1u);
  EXPECT_EQ(d->added[0], QuadOf(snap, "y", "o"));
  ASSERT_EQ(d->removed.size(), 1u);
  EXPECT_EQ(d->removed[0], QuadOf(snap, "x", "o"));
}

TEST(GroupCommitTest, AFailedSyncFailsWhatWasStagedOnTopOfIt) {
  TempDir dir;
  const auto db = dir.path() / "kb.db";
  auto one = TripleStore::Open(db);
  auto two = TripleStore::Open(db);
  ASSERT_TRUE(one.ok() && two.ok());
  WriteBatch other;
  other.Add(Iri("other"), Iri("p"), Iri("o"), kA);
  ASSERT_TRUE((*two)->Commit(other).ok());  // `one`'s next sync finds the file changed

  WriteBatch a, b;
  a.Add(Iri("a"), Iri("p"), Iri("o"), kA);
  b.Add(Iri("b"), Iri("p"), Iri("o"), kA);
  auto ta = (*one)->Stage(a);
  auto tb = (*one)->Stage(b);
  ASSERT_TRUE(ta.ok() && tb.ok());
  EXPECT_EQ((*one)->AwaitDurable(*ta).code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ((*one)->AwaitDurable(*tb).code(), StatusCode::kFailedPrecondition);
  // Back to the durable state: nothing of a or b, in memory or on disk.
  EXPECT_EQ((*one)->GetLatestSnapshot().size(), 0u);
  EXPECT_EQ((*one)->GetSnapshot().size(), 0u);
  EXPECT_FALSE(InFile(db, "a"));
  EXPECT_FALSE(InFile(db, "b"));
}

TEST(GroupCommitTest, CheckpointsRunInTheBackground) {
  TempDir dir;
  const auto db = dir.path() / "kb.db";
  auto kb = TripleStore::Open(db);
  ASSERT_TRUE(kb.ok()) << kb.status();
  // Past SQLite's 1000-page threshold (4 MB): 80 commits of 64 kB literals.
  const std::string text(64 << 10, 'x');
  for (int i = 0; i < 80; ++i) {
    WriteBatch b;
    b.Add(Iri("s" + std::to_string(i)), Iri("p"), Term::Literal(text + std::to_string(i)), kA);
    ASSERT_TRUE((*kb)->Commit(b).ok());
  }
  // The checkpointer thread is signalled, not waited for: poll.
  for (int i = 0; i < 500 && (*kb)->Stats().checkpoints == 0; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  EXPECT_GE((*kb)->Stats().checkpoints, 1u);
  // The database file itself now holds the data (copied out of the WAL).
  EXPECT_GT(std::filesystem::file_size(db), 4u << 20);
  EXPECT_TRUE(InFile(db, "s79"));
}

}  // namespace
}  // namespace somkb::store
