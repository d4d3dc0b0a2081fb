// SPDX-License-Identifier: BSD-3-Clause
//
// The term dictionary: term <-> dense TermId (1, 2, ...). Append-only: an id
// once given never changes or goes away while the store is open.
//
// Thread safety: one writer (the store's commit path, which serializes calls
// to Intern/Append) and any number of concurrent readers (Lookup, Get) with
// no locks. Entries are published with release stores before their id can be
// seen; an old hash table stays alive (retired) until the dictionary dies, so
// a reader probing it while the writer grows the table is safe.
//
// Memory layout (about 9 bytes per IRI/blank node, 14 per literal, plus its
// text): each term is one unaligned arena record, a 4-byte header
//   [u32: value_len (24 bits) | kind << 24][value]
// for an IRI or blank node, a 9-byte one
//   [u32: value_len | typed_string << 30 | 1 << 31][u32: kind << 30 | datatype id][u8:
//   lang_len][value][lang]
// for a literal (its datatype is itself a dictionary IRI, so "xsd:double" is
// stored once, not per literal); a 4-byte arena reference (block << 20 |
// offset) in a chunked id table; and a 4-byte slot in an open-addressing hash table.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string_view>
#include <vector>

#include "somkb/store/term.h"

namespace somkb::store::internal {

class Dictionary {
 public:
  Dictionary();
  ~Dictionary();
  Dictionary(const Dictionary&) = delete;
  Dictionary& operator=(const Dictionary&) = delete;

  // Reader side.
  std::optional<TermId> Lookup(const TermView& term) const;
  TermView Get(TermId id) const;       // requires 1 <= id <= size()
  TermId DatatypeId(TermId id) const;  // the literal's datatype id; 0 otherwise
  std::uint32_t size() const { return size_.load(std::memory_order_acquire); }
  std::size_t memory_bytes() const;

  // Writer side. Intern returns the id of `term`, adding it (and, for a
  // literal, its datatype IRI first) when new. A literal with an empty
  // datatype is taken as xsd:string (rdf:langString with a language).
  TermId Intern(const TermView& term);
  // The same, with HashTerm(term) already computed (term must be normalized:
  // literal datatype set, non-literals with empty datatype/language).
  TermId Intern(const TermView& term, std::size_t hash);
  // Appends a term read back from disk; its id must be size()+1 and its
  // datatype (if any) an existing IRI id. Returns false when it is not.
  bool AppendLoaded(TermId id,
                    TermKind kind,
                    std::string_view value,
                    TermId datatype,
                    std::string_view language,
                    bool typed_string = false);
  // Reserves room for `n` more terms (avoids rehashing during bulk loads).
  void Reserve(std::size_t n);

  static constexpr std::uint32_t kMaxTerms = (1u << 30) - 1;
  static constexpr std::size_t kMaxValueBytes = (1u << 24) - 1;  // 16 MiB per term
  static constexpr std::size_t kMaxLanguageBytes = 255;
  // False when the arena (4 GiB) cannot take `bytes` more of term text.
  bool HasRoom(std::size_t bytes) const;

 private:
  struct Table {
    std::uint32_t mask = 0;
    std::unique_ptr<std::atomic<std::uint32_t>[]> slots;
  };
  static constexpr int kChunkBits = 16;
  static constexpr std::uint32_t kChunkSize = 1u << kChunkBits;
  static constexpr std::uint32_t kMaxChunks = (kMaxTerms >> kChunkBits) + 1;

  const char* Record(TermId id) const;
  std::optional<TermId> LookupHashed(const TermView& term, std::size_t hash) const;
  TermId Append(TermKind kind,
                std::string_view value,
                TermId datatype,
                std::string_view lang,
                bool typed_string,
                std::size_t hash);
  void InsertSlot(Table* table, TermId id, std::size_t hash);
  void Grow(std::uint32_t min_capacity);
  char* Allocate(std::size_t bytes, std::uint32_t* ref);

  std::atomic<std::uint32_t> size_{0};
  static constexpr int kBlockBits = 20;  // 1 MiB blocks; a larger record gets its own block
  static constexpr std::uint32_t kMaxBlocks = 1u << (32 - kBlockBits);

  std::unique_ptr<std::atomic<std::atomic<std::uint32_t>*>[]> chunks_;  // kMaxChunks entries
  std::vector<std::unique_ptr<std::atomic<std::uint32_t>[]>> chunk_storage_;
  std::unique_ptr<std::atomic<const char*>[]> block_ptrs_;  // kMaxBlocks entries
  std::atomic<Table*> table_{nullptr};
  std::vector<std::unique_ptr<Table>> tables_;  // current and retired tables
  std::vector<std::unique_ptr<char[]>> blocks_;
  char* block_cursor_ = nullptr;
  std::uint32_t block_index_ = 0;
  std::size_t block_left_ = 0;
  std::size_t arena_bytes_ = 0;
};

}  // namespace somkb::store::internal
