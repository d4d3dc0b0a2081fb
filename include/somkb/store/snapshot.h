// SPDX-License-Identifier: BSD-3-Clause
//
// A Snapshot is a consistent, unchanging view of a TripleStore at one commit:
// quads, rule sources and metadata. Taking one is cheap (a shared_ptr copy),
// and it stays valid and unchanged while writers commit. Every binding pattern
// of (s, p, o), with or without the graph, is answered by index range scans
// over sorted in-memory arrays (SPO, POS, OSP per graph).
//
// Thread safety: a Snapshot is immutable; any number of threads may use one
// (or copies of it) at once. A QuadCursor belongs to one thread.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "somkb/store/quad.h"
#include "somkb/store/term.h"

namespace somkb::store {

namespace internal {
struct SnapshotState;
class Dictionary;
struct CursorState;
class StoreImpl;
}  // namespace internal

// Streams the quads matching a pattern, in index order within each graph
// (graphs in id order). Keeps its snapshot alive.
class QuadCursor {
 public:
  QuadCursor();
  ~QuadCursor();
  QuadCursor(QuadCursor&&) noexcept;
  QuadCursor& operator=(QuadCursor&&) noexcept;

  // Writes the next match to *out and returns true, or returns false at the end.
  bool Next(Quad* out);

 private:
  friend class Snapshot;
  std::unique_ptr<internal::CursorState> state_;
};

// What the commits since version base_version changed: the quads really
// added and removed (an add of a quad already present, or a removal of an
// absent one, is not listed), each sorted by (graph, s, p, o). Usually one
// commit (base_version = version() - 1); several when a group of concurrent
// commits was made durable by one sync. Readers that keep state derived from
// the base version update it from this instead of re-reading the store.
struct CommitDelta {
  std::uint64_t base_version = 0;
  std::uint64_t version = 0;  // the version the changes made
  std::vector<Quad> added;
  std::vector<Quad> removed;
};

class Snapshot {
 public:
  Snapshot() = default;  // an empty view

  // Calls fn for each match until it returns false. One range scan per graph.
  void Scan(const QuadPattern& pattern, const std::function<bool(const Quad&)>& fn) const;
  // A pull-style stream of the matches (what a backtracking engine wants).
  QuadCursor Match(const QuadPattern& pattern) const;
  // Number of matches, from index bounds: O(log n) per graph, no scan.
  std::uint64_t Count(const QuadPattern& pattern) const;
  bool Contains(const Quad& quad) const;
  // Number of quads in all graphs.
  std::uint64_t size() const;

  // Term <-> id, O(1) hash / array operations. Lookup returns nullopt for a term
  // the store has never seen (then no quad can match it). Get(id) requires an id
  // from this store; the view stays valid while the store is open.
  std::optional<TermId> Lookup(const TermView& term) const;
  std::optional<TermId> LookupIri(std::string_view iri) const {
    return Lookup(TermView(TermKind::kIri, iri));
  }
  TermView Get(TermId id) const;
  // Number of distinct terms in the dictionary at this snapshot.
  std::uint64_t term_count() const;

  // Graph ids that hold at least one quad, in id order.
  std::vector<TermId> Graphs() const;

  // Rule sources: names in sorted order, and the text of one (nullopt if absent).
  std::vector<std::string> RuleSourceNames() const;
  std::optional<std::string> RuleSource(const std::string& name) const;
  std::optional<std::string> Meta(const std::string& key) const;
  // Every metadata entry whose key starts with `prefix` (e.g. "prefix." for
  // the namespace prefixes recorded by loads).
  std::map<std::string, std::string> MetaWithPrefix(const std::string& prefix) const;

  // Commit sequence number this snapshot shows (0 = empty store).
  std::uint64_t version() const;
  // The changes that turned version delta()->base_version into this
  // snapshot; nullptr when not known (version 0, or the state a file was
  // opened with).
  const CommitDelta* delta() const;
  // The deltas that turned `version` into this snapshot, oldest first, when
  // the store still knows them (the last kKeptDeltas published changes);
  // false otherwise. A reader whose derived state lags several commits
  // behind (concurrent writers publish out of turn) steps over all of them.
  bool DeltasSince(std::uint64_t version, std::vector<const CommitDelta*>* out) const;
  static constexpr std::size_t kKeptDeltas = 64;

 private:
  friend class TripleStore;
  friend class internal::StoreImpl;
  explicit Snapshot(std::shared_ptr<const internal::SnapshotState> state)
      : state_(std::move(state)) {}
  std::shared_ptr<const internal::SnapshotState> state_;
};

}  // namespace somkb::store
