// SPDX-License-Identifier: BSD-3-Clause
//
// The durable copy of a store: one SQLite file in WAL mode with
// synchronous=FULL (see triple_store.h for why). Tables:
//   meta(key, value)                        schema version, creation time, commit_seq
//   terms(id, kind, value, datatype, lang)  the dictionary, ids as in memory
//   quads(g, s, p, o)                       WITHOUT ROWID, primary key (g, s, p, o)
//   rules(name, text)                       rule sources
// Each commit (or group of commits) is one BEGIN IMMEDIATE ... COMMIT
// transaction: one sync of the WAL. SQLite's automatic checkpoint (inside the
// commit that passes 1000 WAL pages, with two more syncs) is replaced by a
// background thread on a second connection.
//
// Thread safety: none; the store calls it from one thread at a time.
#pragma once

#include <atomic>
#include <condition_variable>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "somkb/base/result.h"
#include "somkb/base/status.h"
#include "somkb/store/quad.h"
#include "somkb/store/write_batch.h"
#include "store/dictionary.h"
#include "store/index.h"

struct sqlite3;

namespace somkb::store::internal {

struct CommitData {
  const Dictionary* dict = nullptr;
  TermId first_new_term = 1;  // terms [first_new_term, last_term] are new on disk
  TermId last_term = 0;
  const std::vector<Quad>* adds = nullptr;
  const std::vector<Quad>* dels = nullptr;
  const std::vector<WriteBatch::RuleOp>* rules = nullptr;
  const std::vector<std::pair<std::string, std::string>>* meta = nullptr;
  std::uint64_t expected_version = 0;  // commit_seq on disk before this commit
  std::uint64_t new_version = 0;
};

struct LoadedData {
  std::vector<std::pair<TermId, std::vector<Key>>> graphs;  // SPO-sorted per graph
  std::map<std::string, std::string> rules;
  std::map<std::string, std::string> meta;
  std::uint64_t version = 0;
};

class SqliteBackend {
 public:
  static Result<std::unique_ptr<SqliteBackend>> Open(const std::filesystem::path& path,
                                                     bool read_only);
  ~SqliteBackend();
  SqliteBackend(const SqliteBackend&) = delete;
  SqliteBackend& operator=(const SqliteBackend&) = delete;

  // Reads everything into `dict` (which must be empty) and `out`.
  Status Load(Dictionary* dict, LoadedData* out);
  // Writes one commit atomically; on error nothing of it is on disk.
  Status Commit(const CommitData& data);
  // Writes the commits in order in one transaction; on error none is on disk.
  Status Commit(const std::vector<CommitData>& group);
  // Background checkpoints run so far.
  std::uint64_t checkpoints() const { return checkpoints_.load(std::memory_order_relaxed); }
  // Bytes of the database file plus its WAL.
  std::uint64_t FileBytes() const;

 private:
  SqliteBackend(sqlite3* db, std::filesystem::path path) : db_(db), path_(std::move(path)) {}
  Status Exec(const char* sql);
  Status Error(int rc, const std::string& what) const;
  Status CommitLocked(const CommitData& data);
  Status ReadQuads(std::vector<std::pair<TermId, std::vector<Key>>>* graphs,
                   TermId* max_seen,
                   std::uint64_t* seq);

  static int OnWalCommit(void* self, sqlite3* db, const char* name, int pages);
  void StartCheckpointer();

  static constexpr int kCheckpointPages = 1000;  // SQLite's own default threshold

  sqlite3* db_;
  std::filesystem::path path_;
  sqlite3* ckpt_db_ = nullptr;
  std::thread checkpointer_;
  std::mutex ckpt_mu_;
  std::condition_variable ckpt_cv_;
  bool ckpt_wanted_ = false, ckpt_stop_ = false;
  std::atomic<std::uint64_t> checkpoints_{0};
};

}  // namespace somkb::store::internal
