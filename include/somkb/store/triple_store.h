// SPDX-License-Identifier: BSD-3-Clause
//
// A TripleStore is the knowledge base's quad store: a term dictionary plus
// quads in graphs T, A, S and user graphs. Queries are answered from
// in-memory indexes (take a Snapshot); writes go through Commit(WriteBatch).
// Two kinds behind this one API:
//  - OpenMemory(): memory only, for tests and scratch KBs.
//  - Open(path): durable, backed by a SQLite file (created when missing) that
//    is loaded into memory at open. SQLite runs in WAL mode with
//    synchronous=FULL: WAL+FULL syncs the log on every commit, so a Commit that
//    returned OK survives kill -9 and power loss; NORMAL would be faster but may
//    lose the last commits on power loss. A commit is one SQLite transaction,
//    so a crash never leaves half a batch.
// One process at a time should write a database file: a commit checks that
// no other process wrote the file since it was opened and fails otherwise.
//
// Group commit: concurrent commits share syncs. A commit is applied in memory
// (Stage), then made durable (AwaitDurable): the first waiting thread writes
// every commit staged so far in one SQLite transaction (one sync of the WAL)
// while later ones stage behind it, and each returns only once the sync that
// covers its commit is done. Readers see a commit only once it is durable;
// checkpoints of the WAL into the database file run on a background thread,
// never inside a commit.
//
// Thread safety: all methods may be called from any thread. Stages are
// serialized (one at a time, in memory); readers never wait for a writer
// beyond a pointer swap, and a Snapshot never shows half a batch.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <string>

#include "somkb/base/result.h"
#include "somkb/base/status.h"
#include "somkb/store/snapshot.h"
#include "somkb/store/write_batch.h"

namespace somkb::store {

namespace internal {
class StoreImpl;
}

struct StoreOptions {
  // Merge the small per-commit index deltas of a graph into its base when
  // there are more than this many (bounds the cost of each scan).
  int max_deltas = 8;
  // Keep a commit's changes for Snapshot::delta() when it changed at most this
  // many quads; past that (bulk loads) readers re-read the store instead, so
  // a large load does not hold a second copy of itself.
  std::size_t max_delta_quads = 100'000;
  // Open an existing file read-only (Commit then fails with FailedPrecondition).
  bool read_only = false;
};

// Figures for `somkb stats`.
struct StoreStats {
  std::uint64_t quads = 0;
  std::uint64_t terms = 0;                         // distinct terms in the dictionary
  std::map<std::string, std::uint64_t> per_graph;  // graph IRI -> quads
  std::uint64_t rule_sources = 0;
  std::uint64_t file_bytes = 0;    // db + WAL on disk; 0 for memory stores
  std::uint64_t memory_bytes = 0;  // estimated heap used by indexes + dictionary
  std::uint64_t commits = 0;       // non-empty commits since open
  std::uint64_t syncs = 0;         // durable transactions (syncs of the WAL) since open
  std::uint64_t checkpoints = 0;   // background WAL checkpoints since open
};

class TripleStore {
 public:
  // A memory-only store.
  static std::unique_ptr<TripleStore> OpenMemory(const StoreOptions& options = {});
  // Opens (creating when missing) a SQLite-backed store. Errors: IOError when
  // the file cannot be created/opened, Corruption when it is not a somkb
  // database or is damaged, FailedPrecondition when another process holds it.
  static Result<std::unique_ptr<TripleStore>> Open(const std::filesystem::path& path,
                                                   const StoreOptions& options = {});
  ~TripleStore();
  TripleStore(const TripleStore&) = delete;
  TripleStore& operator=(const TripleStore&) = delete;

  // The current committed state.
  Snapshot GetSnapshot() const;

  // The committed state as the next Stage() sees it: GetSnapshot() plus the
  // commits staged but not yet durable. For writers that compute a batch from
  // the state it will apply to; readers use GetSnapshot().
  Snapshot GetLatestSnapshot() const;

  // Applies the batch atomically; durable when it returns OK. On error the
  // store (memory and disk) is exactly as before. An empty batch is a no-op.
  // Stage() then AwaitDurable().
  Status Commit(const WriteBatch& batch);
  // Validates the batch and applies it in memory on top of every commit
  // staged before; returns the ticket to await (0 for an empty batch). Not
  // visible to GetSnapshot() until durable. Validation errors leave the store
  // as before.
  Result<std::uint64_t> Stage(const WriteBatch& batch);
  // Returns once the commit of `ticket` is durable (OK: readers now see it)
  // or failed; a failed sync fails every commit staged on top of it too, and
  // the store goes back to its durable state. Call once per ticket.
  Status AwaitDurable(std::uint64_t ticket);

  // Cheap O(1) dictionary access without taking a snapshot.
  std::optional<TermId> Lookup(const TermView& term) const;
  TermView Get(TermId id) const;

  StoreStats Stats() const;
  // Path of the database file; empty for memory stores.
  const std::filesystem::path& path() const;
  bool durable() const { return !path().empty(); }

 private:
  explicit TripleStore(std::unique_ptr<internal::StoreImpl> impl);
  std::unique_ptr<internal::StoreImpl> impl_;
};

}  // namespace somkb::store
