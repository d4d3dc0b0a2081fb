// SPDX-License-Identifier: BSD-3-Clause
//
// A WriteBatch collects additions and removals of quads, rule sources and
// metadata; TripleStore::Commit applies it as one durable transaction (all of
// it or none of it). A batch keeps its own small term table, so it can be
// filled by any thread without touching the store, and a failed batch leaves
// no trace in the store (not even dictionary entries).
//
// Thread safety: a WriteBatch is not shared between threads while filled.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "somkb/store/quad.h"
#include "somkb/store/term.h"

namespace somkb::store {

class WriteBatch {
 public:
  // A reference to a term inside a batch: either a store TermId (from a
  // Snapshot) or a term the batch interned itself.
  using Ref = std::uint32_t;

  WriteBatch() = default;
  WriteBatch(WriteBatch&&) noexcept = default;
  WriteBatch& operator=(WriteBatch&&) noexcept = default;
  WriteBatch(const WriteBatch&) = delete;
  WriteBatch& operator=(const WriteBatch&) = delete;

  // Interns `term` in the batch (repeated terms share one entry).
  Ref Intern(const TermView& term);
  // Refers to a term the store already has (an id from a Snapshot of the store
  // this batch is committed to). Ids must be < 2^31.
  static Ref FromId(TermId id) { return id; }

  // Adds (s, p, o) to graph g; adding a quad already present is a no-op.
  void Add(Ref s, Ref p, Ref o, Ref g);
  void Add(const Term& s, const Term& p, const Term& o, const Term& g) {
    Add(Intern(s), Intern(p), Intern(o), Intern(g));
  }
  void Add(const Quad& q) { Add(q.s, q.p, q.o, q.g); }
  // Removes a quad; removing an absent quad is a no-op. Operations apply in
  // the order they were made, so Add then Remove of one quad leaves it absent.
  void Remove(Ref s, Ref p, Ref o, Ref g);
  void Remove(const Term& s, const Term& p, const Term& o, const Term& g) {
    Remove(Intern(s), Intern(p), Intern(o), Intern(g));
  }
  void Remove(const Quad& q) { Remove(q.s, q.p, q.o, q.g); }

  // Stores (or replaces) the rule source `name` (e.g. "kb/spatial.pl"); the
  // store does not parse it.
  void PutRuleSource(std::string name, std::string text);
  void RemoveRuleSource(std::string name);
  // Sets a metadata entry (keys starting with "somkb." are reserved).
  void PutMeta(std::string key, std::string value);

  // Number of quad operations in the batch.
  std::size_t size() const { return ops_.size(); }
  bool empty() const { return ops_.empty() && rules_.empty() && meta_.empty(); }
  void Clear();

  // Internal representation, read by the store when committing.
  static constexpr Ref kLocalBit = 0x80000000u;
  struct Op {
    Ref s, p, o, g;
    bool add;
  };
  struct RuleOp {
    std::string name;
    std::string text;
    bool put;
  };
  const std::vector<Op>& ops() const { return ops_; }
  // Terms the batch interned: local ref i | kLocalBit is local_term(i).
  std::size_t local_term_count() const { return offsets_.size(); }
  TermView local_term(std::size_t i) const;
  std::size_t local_term_hash(std::size_t i) const { return hashes_[i]; }
  const std::vector<RuleOp>& rule_ops() const { return rules_; }
  const std::vector<std::pair<std::string, std::string>>& meta() const { return meta_; }

 private:
  Ref Find(const TermView& term, std::size_t hash) const;
  Ref Append(const TermView& term, std::size_t hash);
  void Rehash(std::size_t capacity);

  std::vector<Op> ops_;
  // Interned terms, packed (no allocation per term): record i starts at
  // offsets_[i] in bytes_ as [kind u8][lang_len u8][value_len u32][datatype
  // local index u32][value][lang]; slots_ is an open-addressing index.
  std::string bytes_;
  std::vector<std::uint64_t> offsets_;
  std::vector<std::size_t> hashes_;
  std::vector<std::uint32_t> slots_;  // local index + 1; 0 = empty
  std::vector<RuleOp> rules_;
  std::vector<std::pair<std::string, std::string>> meta_;
};

}  // namespace somkb::store
