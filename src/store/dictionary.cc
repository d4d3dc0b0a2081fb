// SPDX-License-Identifier: BSD-3-Clause
#include "store/dictionary.h"

#include <cstring>

#include "somkb/base/check.h"

namespace somkb::store::internal {
namespace {

constexpr std::size_t kHeaderBytes = 12;
constexpr std::size_t kBlockBytes = 1 << 20;

struct Header {
  std::uint32_t value_len;
  std::uint32_t datatype;
  std::uint8_t kind;
  std::uint16_t lang_len;
};

Header ReadHeader(const char* rec) {
  Header h;
  std::memcpy(&h.value_len, rec, 4);
  std::memcpy(&h.datatype, rec + 4, 4);
  h.kind = static_cast<std::uint8_t>(rec[8]);
  std::memcpy(&h.lang_len, rec + 10, 2);
  return h;
}

TermView Normalized(const TermView& t) {
  TermView v = t;
  if (v.kind == TermKind::kLiteral && v.datatype.empty()) {
    v.datatype = v.language.empty() ? vocab::kXsdString : vocab::kRdfLangString;
  }
  if (v.kind != TermKind::kLiteral) {
    v.datatype = {};
    v.language = {};
  }
  return v;
}

}  // namespace

Dictionary::Dictionary() : chunks_(new std::atomic<std::atomic<const char*>*>[kMaxChunks]) {
  for (std::uint32_t i = 0; i < kMaxChunks; ++i) chunks_[i].store(nullptr, std::memory_order_relaxed);
  Grow(1024);
}

Dictionary::~Dictionary() = default;

const char* Dictionary::Record(TermId id) const {
  std::atomic<const char*>* chunk = chunks_[id >> kChunkBits].load(std::memory_order_acquire);
  return chunk[id & (kChunkSize - 1)].load(std::memory_order_acquire);
}

TermView Dictionary::Get(TermId id) const {
  SOMKB_CHECK(id != 0 && id <= size());
  const char* rec = Record(id);
  Header h = ReadHeader(rec);
  TermView v;
  v.kind = static_cast<TermKind>(h.kind);
  v.value = std::string_view(rec + kHeaderBytes, h.value_len);
  if (h.lang_len != 0) v.language = std::string_view(rec + kHeaderBytes + h.value_len, h.lang_len);
  if (h.datatype != 0) {
    const char* dt = Record(h.datatype);
    Header dh = ReadHeader(dt);
    v.datatype = std::string_view(dt + kHeaderBytes, dh.value_len);
  }
  return v;
}

TermId Dictionary::DatatypeId(TermId id) const {
  SOMKB_CHECK(id != 0 && id <= size());
  return ReadHeader(Record(id)).datatype;
}

std::optional<TermId> Dictionary::Lookup(const TermView& term) const {
  TermView t = Normalized(term);
  return LookupHashed(t, HashTerm(t));
}

std::optional<TermId> Dictionary::LookupHashed(const TermView& t, std::size_t hash) const {
  const Table* table = table_.load(std::memory_order_acquire);
  std::uint32_t i = static_cast<std::uint32_t>(hash) & table->mask;
  for (;;) {
    TermId id = table->slots[i].load(std::memory_order_acquire);
    if (id == 0) return std::nullopt;
    if (Get(id) == t) return id;
    i = (i + 1) & table->mask;
  }
}

void Dictionary::InsertSlot(Table* table, TermId id, std::size_t hash) {
  std::uint32_t i = static_cast<std::uint32_t>(hash) & table->mask;
  while (table->slots[i].load(std::memory_order_relaxed) != 0) i = (i + 1) & table->mask;
  table->slots[i].store(id, std::memory_order_release);
}

void Dictionary::Grow(std::uint32_t min_capacity) {
  std::uint32_t cap = 1024;
  while (cap < min_capacity) cap <<= 1;
  auto table = std::make_unique<Table>();
  table->mask = cap - 1;
  table->slots.reset(new std::atomic<std::uint32_t>[cap]);
  for (std::uint32_t i = 0; i < cap; ++i) table->slots[i].store(0, std::memory_order_relaxed);
  std::uint32_t n = size();
  for (TermId id = 1; id <= n; ++id) InsertSlot(table.get(), id, HashTerm(Get(id)));
  table_.store(table.get(), std::memory_order_release);
  // Retired tables stay allocated: a reader may still be probing one. Their
  // sizes halve, so together they cost less than the current table.
  tables_.push_back(std::move(table));
}

void Dictionary::Reserve(std::size_t n) {
  std::size_t want = (static_cast<std::size_t>(size()) + n) * 10 / 7 + 1;
  const Table* t = table_.load(std::memory_order_relaxed);
  if (want > static_cast<std::size_t>(t->mask) + 1 && want < (1ull << 32)) {
    Grow(static_cast<std::uint32_t>(want));
  }
}

char* Dictionary::Allocate(std::size_t bytes) {
  bytes = (bytes + 3) & ~std::size_t{3};
  if (bytes > block_left_) {
    std::size_t size = bytes > kBlockBytes / 4 ? bytes : kBlockBytes;
    blocks_.emplace_back(new char[size]);
    block_cursor_ = blocks_.back().get();
    block_left_ = size;
    arena_bytes_ += size;
  }
  char* p = block_cursor_;
  block_cursor_ += bytes;
  block_left_ -= bytes;
  return p;
}

TermId Dictionary::Append(TermKind kind, std::string_view value, TermId datatype,
                          std::string_view lang, std::size_t hash) {
  TermId id = size() + 1;
  SOMKB_CHECK(id <= kMaxTerms);
  SOMKB_CHECK(value.size() < (1ull << 32) && lang.size() < (1u << 16));
  char* rec = Allocate(kHeaderBytes + value.size() + lang.size());
  std::uint32_t vlen = static_cast<std::uint32_t>(value.size());
  std::uint16_t llen = static_cast<std::uint16_t>(lang.size());
  std::memcpy(rec, &vlen, 4);
  std::memcpy(rec + 4, &datatype, 4);
  rec[8] = static_cast<char>(kind);
  rec[9] = 0;
  std::memcpy(rec + 10, &llen, 2);
  if (!value.empty()) std::memcpy(rec + kHeaderBytes, value.data(), value.size());
  if (!lang.empty()) std::memcpy(rec + kHeaderBytes + value.size(), lang.data(), lang.size());

  std::uint32_t chunk = id >> kChunkBits;
  std::atomic<const char*>* slots = chunks_[chunk].load(std::memory_order_relaxed);
  if (slots == nullptr) {
    chunk_storage_.emplace_back(new std::atomic<const char*>[kChunkSize]);
    slots = chunk_storage_.back().get();
    for (std::uint32_t i = 0; i < kChunkSize; ++i) slots[i].store(nullptr, std::memory_order_relaxed);
    chunks_[chunk].store(slots, std::memory_order_release);
  }
  slots[id & (kChunkSize - 1)].store(rec, std::memory_order_release);
  size_.store(id, std::memory_order_release);

  Table* table = table_.load(std::memory_order_relaxed);
  if (static_cast<std::uint64_t>(id) * 10 > (static_cast<std::uint64_t>(table->mask) + 1) * 7) {
    Grow((table->mask + 1) * 2);  // rehashes every id, including this one
  } else {
    InsertSlot(table, id, hash);
  }
  return id;
}

TermId Dictionary::Intern(const TermView& term) {
  TermView t = Normalized(term);
  return Intern(t, HashTerm(t));
}

TermId Dictionary::Intern(const TermView& t, std::size_t hash) {
  if (auto id = LookupHashed(t, hash)) return *id;
  TermId dt = 0;
  if (t.kind == TermKind::kLiteral) dt = Intern(TermView(TermKind::kIri, t.datatype));
  return Append(t.kind, t.value, dt, t.language, hash);
}

bool Dictionary::AppendLoaded(TermId id, TermKind kind, std::string_view value, TermId datatype,
                              std::string_view language) {
  if (id != size() + 1) return false;
  if (kind != TermKind::kIri && kind != TermKind::kBlank && kind != TermKind::kLiteral) return false;
  if (kind == TermKind::kLiteral) {
    if (datatype == 0 || datatype >= id) return false;
    if (ReadHeader(Record(datatype)).kind != static_cast<std::uint8_t>(TermKind::kIri)) return false;
  } else if (datatype != 0 || !language.empty()) {
    return false;
  }
  if (language.size() >= (1u << 16)) return false;
  TermView v(kind, value, {}, language);
  if (datatype != 0) {
    const char* dt = Record(datatype);
    v.datatype = std::string_view(dt + kHeaderBytes, ReadHeader(dt).value_len);
  }
  if (Lookup(v)) return false;  // the same term twice: the file is damaged
  Append(kind, value, datatype, language, HashTerm(v));
  return true;
}

std::size_t Dictionary::memory_bytes() const {
  std::size_t bytes = arena_bytes_ + chunk_storage_.size() * kChunkSize * sizeof(void*) +
                      kMaxChunks * sizeof(void*);
  for (const auto& t : tables_) bytes += (static_cast<std::size_t>(t->mask) + 1) * 4;
  return bytes;
}

}  // namespace somkb::store::internal
