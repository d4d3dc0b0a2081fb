// SPDX-License-Identifier: BSD-3-Clause
//
// The durable copy of a store: one SQLite file in WAL mode with
// synchronous=FULL (see triple_store.h for why). Tables:
//   meta(key, value)                        schema version, creation time, commit_seq
//   terms(id, kind, value, datatype, lang)  the dictionary, ids as in memory
//   quads(g, s, p, o)                       WITHOUT ROWID, primary key (g, s, p, o)
//   rules(name, text)                       rule sources
// Each commit is one BEGIN IMMEDIATE ... COMMIT transaction.
//
// Thread safety: none; the store calls it under its commit mutex.
#pragma once

#include <filesystem>
#include <map>
#include <memory>
#include <string>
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

  sqlite3* db_;
  std::filesystem::path path_;
};

}  // namespace somkb::store::internal
