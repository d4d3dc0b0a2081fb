// SPDX-License-Identifier: BSD-3-Clause
#include "store/dictionary.h"

#include <cstring>

#include "somkb/base/check.h"

namespace somkb::store::internal {
namespace {

// Most terms are IRIs or blank nodes with neither datatype nor language, so
// they get a 4-byte header; literals a 9-byte one (about 1 MB less per 300k
// IRIs than one 8-byte header for all).
//   short: [u32: value_len (24 bits) | kind << 24]                 (bit 31 clear)
//   long:  [u32: value_len | typed << 30 | 1 << 31][u32: kind << 30 | datatype id][u8: lang_len]
// where `typed` marks a literal written "x"^^xsd:string (TermView::typed_string).
constexpr std::size_t kShortHeaderBytes = 4;
constexpr std::size_t kLongHeaderBytes = 9;
constexpr std::uint32_t kLongBit = 1u << 31;
constexpr std::uint32_t kTypedStringBit = 1u << 30;
constexpr std::size_t kBlockBytes = 1 << 20;

struct Header {
  std::uint32_t value_len;
  std::uint32_t datatype;
  std::uint8_t kind;
  std::uint16_t lang_len;
  std::uint8_t bytes;  // header size: where the value starts
  bool typed_string;
};

Header ReadHeader(const char* rec) {
  std::uint32_t w0;
  std::memcpy(&w0, rec, 4);
  Header h;
  h.value_len = w0 & 0xFFFFFFu;
  if ((w0 & kLongBit) == 0) {
    h.kind = static_cast<std::uint8_t>((w0 >> 24) & 3u);
    h.datatype = 0;
    h.lang_len = 0;
    h.bytes = kShortHeaderBytes;
    h.typed_string = false;
    return h;
  }
  std::uint32_t w1;
  std::memcpy(&w1, rec + 4, 4);
  h.kind = static_cast<std::uint8_t>(w1 >> 30);
  h.datatype = w1 & 0x3FFFFFFFu;
  h.lang_len = static_cast<std::uint8_t>(rec[8]);
  h.bytes = kLongHeaderBytes;
  h.typed_string = (w0 & kTypedStringBit) != 0;
  return h;
}

}  // namespace

Dictionary::Dictionary()
    : chunks_(new std::atomic<std::atomic<std::uint32_t>*>[kMaxChunks]),
      block_ptrs_(new std::atomic<const char*>[kMaxBlocks]) {
  for (std::uint32_t i = 0; i < kMaxChunks; ++i)
    chunks_[i].store(nullptr, std::memory_order_relaxed);
  for (std::uint32_t i = 0; i < kMaxBlocks; ++i)
    block_ptrs_[i].store(nullptr, std::memory_order_relaxed);
  Grow(1024);
}

Dictionary::~Dictionary() = default;

const char* Dictionary::Record(TermId id) const {
  std::atomic<std::uint32_t>* chunk = chunks_[id >> kChunkBits].load(std::memory_order_acquire);
  std::uint32_t ref = chunk[id & (kChunkSize - 1)].load(std::memory_order_acquire);
  const char* block = block_ptrs_[ref >> kBlockBits].load(std::memory_order_acquire);
  return block + (ref & ((1u << kBlockBits) - 1));
}

bool Dictionary::HasRoom(std::size_t bytes) const {
  std::size_t blocks_needed = bytes / (kBlockBytes / 2) + 2;
  return blocks_.size() + blocks_needed < kMaxBlocks;
}

TermView Dictionary::Get(TermId id) const {
  SOMKB_CHECK(id != 0 && id <= size());
  const char* rec = Record(id);
  Header h = ReadHeader(rec);
  TermView v;
  v.kind = static_cast<TermKind>(h.kind);
  v.value = std::string_view(rec + h.bytes, h.value_len);
  v.typed_string = h.typed_string;
  if (h.lang_len != 0) v.language = std::string_view(rec + h.bytes + h.value_len, h.lang_len);
  if (h.datatype != 0) {
    const char* dt = Record(h.datatype);
    Header dh = ReadHeader(dt);
    v.datatype = std::string_view(dt + dh.bytes, dh.value_len);
  }
  return v;
}

TermId Dictionary::DatatypeId(TermId id) const {
  SOMKB_CHECK(id != 0 && id <= size());
  return ReadHeader(Record(id)).datatype;
}

std::optional<TermId> Dictionary::Lookup(const TermView& term) const {
  TermView t = Canonical(term);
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

char* Dictionary::Allocate(std::size_t bytes, std::uint32_t* ref) {
  if (bytes > block_left_) {
    SOMKB_CHECK(blocks_.size() < kMaxBlocks);  // callers check HasRoom() first
    // A big record gets a block of its own, so the current block keeps filling.
    bool own = bytes > kBlockBytes / 4;
    std::size_t size = own ? bytes : kBlockBytes;
    blocks_.emplace_back(new char[size]);
    auto index = static_cast<std::uint32_t>(blocks_.size() - 1);
    block_ptrs_[index].store(blocks_.back().get(), std::memory_order_release);
    arena_bytes_ += size;
    if (own) {
      *ref = index << kBlockBits;
      return blocks_.back().get();
    }
    block_cursor_ = blocks_.back().get();
    block_index_ = index;
    block_left_ = size;
  }
  char* p = block_cursor_;
  *ref = block_index_ << kBlockBits | static_cast<std::uint32_t>(kBlockBytes - block_left_);
  block_cursor_ += bytes;
  block_left_ -= bytes;
  return p;
}

TermId Dictionary::Append(TermKind kind,
                          std::string_view value,
                          TermId datatype,
                          std::string_view lang,
                          bool typed_string,
                          std::size_t hash) {
  TermId id = size() + 1;
  SOMKB_CHECK(id <= kMaxTerms);
  SOMKB_CHECK(value.size() <= kMaxValueBytes && lang.size() <= kMaxLanguageBytes);
  std::uint32_t ref = 0;
  const bool long_form = datatype != 0 || !lang.empty();
  const std::size_t header = long_form ? kLongHeaderBytes : kShortHeaderBytes;
  char* rec = Allocate(header + value.size() + lang.size(), &ref);
  std::uint32_t w0 = static_cast<std::uint32_t>(value.size());
  if (long_form) {
    w0 |= kLongBit;
    if (typed_string) w0 |= kTypedStringBit;
    std::uint32_t w1 = static_cast<std::uint32_t>(kind) << 30 | datatype;
    std::memcpy(rec + 4, &w1, 4);
    rec[8] = static_cast<char>(static_cast<std::uint8_t>(lang.size()));
  } else {
    w0 |= static_cast<std::uint32_t>(kind) << 24;
  }
  std::memcpy(rec, &w0, 4);
  if (!value.empty()) std::memcpy(rec + header, value.data(), value.size());
  if (!lang.empty()) std::memcpy(rec + header + value.size(), lang.data(), lang.size());

  std::uint32_t chunk = id >> kChunkBits;
  std::atomic<std::uint32_t>* slots = chunks_[chunk].load(std::memory_order_relaxed);
  if (slots == nullptr) {
    chunk_storage_.emplace_back(new std::atomic<std::uint32_t>[kChunkSize]);
    slots = chunk_storage_.back().get();
    for (std::uint32_t i = 0; i < kChunkSize; ++i) slots[i].store(0, std::memory_order_relaxed);
    chunks_[chunk].store(slots, std::memory_order_release);
  }
  slots[id & (kChunkSize - 1)].store(ref, std::memory_order_release);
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
  TermView t = Canonical(term);
  return Intern(t, HashTerm(t));
}

TermId Dictionary::Intern(const TermView& t, std::size_t hash) {
  if (auto id = LookupHashed(t, hash)) return *id;
  TermId dt = 0;
  if (t.kind == TermKind::kLiteral) dt = Intern(TermView(TermKind::kIri, t.datatype));
  return Append(t.kind, t.value, dt, t.language, t.typed_string, hash);
}

bool Dictionary::AppendLoaded(TermId id,
                              TermKind kind,
                              std::string_view value,
                              TermId datatype,
                              std::string_view language,
                              bool typed_string) {
  if (id != size() + 1) return false;
  if (kind != TermKind::kIri && kind != TermKind::kBlank && kind != TermKind::kLiteral)
    return false;
  if (kind == TermKind::kLiteral) {
    if (datatype == 0 || datatype >= id) return false;
    if (ReadHeader(Record(datatype)).kind != static_cast<std::uint8_t>(TermKind::kIri))
      return false;
  } else if (datatype != 0 || !language.empty()) {
    return false;
  }
  if (language.size() > kMaxLanguageBytes || value.size() > kMaxValueBytes) return false;
  if (!HasRoom(value.size() + language.size() + kLongHeaderBytes)) return false;
  TermView v(kind, value, {}, language);
  v.typed_string = typed_string;
  if (datatype != 0) {
    const char* dt = Record(datatype);
    Header dh = ReadHeader(dt);
    v.datatype = std::string_view(dt + dh.bytes, dh.value_len);
  }
  if (typed_string && Canonical(v) != v) return false;
  if (Lookup(v)) return false;  // the same term twice: the file is damaged
  Append(kind, value, datatype, language, typed_string, HashTerm(v));
  return true;
}

std::size_t Dictionary::memory_bytes() const {
  std::size_t bytes = arena_bytes_ + chunk_storage_.size() * kChunkSize * sizeof(std::uint32_t) +
                      kMaxChunks * sizeof(void*) + kMaxBlocks * sizeof(void*);
  for (const auto& t : tables_) bytes += (static_cast<std::size_t>(t->mask) + 1) * 4;
  return bytes;
}

}  // namespace somkb::store::internal
