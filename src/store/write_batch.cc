// SPDX-License-Identifier: BSD-3-Clause
#include "somkb/store/write_batch.h"

#include <cstring>

#include "somkb/base/check.h"

namespace somkb::store {
namespace {
constexpr std::size_t kHeader = 10;
}  // namespace

TermView WriteBatch::local_term(std::size_t i) const {
  const char* rec = bytes_.data() + offsets_[i];
  std::uint32_t vlen, dt;
  std::memcpy(&vlen, rec + 2, 4);
  std::memcpy(&dt, rec + 6, 4);
  auto lang_len = static_cast<unsigned char>(rec[1]);
  TermView v;
  v.kind = static_cast<TermKind>(rec[0] & 7);
  v.typed_string = (rec[0] & 8) != 0;
  v.value = std::string_view(rec + kHeader, vlen);
  if (lang_len != 0) v.language = std::string_view(rec + kHeader + vlen, lang_len);
  if (v.kind == TermKind::kLiteral) v.datatype = local_term(dt).value;
  return v;
}

WriteBatch::Ref WriteBatch::Find(const TermView& term, std::size_t hash) const {
  if (slots_.empty()) return 0;
  std::size_t mask = slots_.size() - 1;
  for (std::size_t i = hash & mask;; i = (i + 1) & mask) {
    std::uint32_t s = slots_[i];
    if (s == 0) return 0;
    if (hashes_[s - 1] == hash && local_term(s - 1) == term) return (s - 1) | kLocalBit;
  }
}

void WriteBatch::Rehash(std::size_t capacity) {
  slots_.assign(capacity, 0);
  std::size_t mask = capacity - 1;
  for (std::size_t k = 0; k < hashes_.size(); ++k) {
    std::size_t i = hashes_[k] & mask;
    while (slots_[i] != 0) i = (i + 1) & mask;
    slots_[i] = static_cast<std::uint32_t>(k + 1);
  }
}

WriteBatch::Ref WriteBatch::Append(const TermView& term, std::size_t hash) {
  SOMKB_CHECK(offsets_.size() + 1 < kLocalBit);
  std::uint32_t dt = 0;
  if (term.kind == TermKind::kLiteral) {
    dt = Intern(TermView(TermKind::kIri, term.datatype)) & ~kLocalBit;
  }
  std::uint32_t vlen = static_cast<std::uint32_t>(term.value.size());
  std::string_view lang = term.language.substr(0, 255);
  char header[kHeader];
  // Bit 3 of the kind byte: a literal written "x"^^xsd:string.
  header[0] = static_cast<char>(static_cast<int>(term.kind) | (term.typed_string ? 8 : 0));
  header[1] = static_cast<char>(lang.size());
  std::memcpy(header + 2, &vlen, 4);
  std::memcpy(header + 6, &dt, 4);
  offsets_.push_back(bytes_.size());
  bytes_.append(header, kHeader).append(term.value).append(lang);
  hashes_.push_back(hash);
  Ref ref = static_cast<Ref>(offsets_.size() - 1) | kLocalBit;
  if ((offsets_.size()) * 10 > slots_.size() * 7) {
    Rehash(slots_.empty() ? 256 : slots_.size() * 2);
  } else {
    std::size_t mask = slots_.size() - 1;
    std::size_t i = hash & mask;
    while (slots_[i] != 0) i = (i + 1) & mask;
    slots_[i] = static_cast<std::uint32_t>(offsets_.size());
  }
  return ref;
}

WriteBatch::Ref WriteBatch::Intern(const TermView& term) {
  TermView key = Canonical(term);
  std::size_t hash = HashTerm(key);
  if (Ref r = Find(key, hash)) return r;
  return Append(key, hash);
}

void WriteBatch::Add(Ref s, Ref p, Ref o, Ref g) { ops_.push_back(Op{s, p, o, g, true}); }
void WriteBatch::Remove(Ref s, Ref p, Ref o, Ref g) { ops_.push_back(Op{s, p, o, g, false}); }

void WriteBatch::PutRuleSource(std::string name, std::string text) {
  rules_.push_back(RuleOp{std::move(name), std::move(text), true});
}
void WriteBatch::RemoveRuleSource(std::string name) {
  rules_.push_back(RuleOp{std::move(name), {}, false});
}
void WriteBatch::PutMeta(std::string key, std::string value) {
  meta_.emplace_back(std::move(key), std::move(value));
}

void WriteBatch::Clear() {
  ops_.clear();
  bytes_.clear();
  offsets_.clear();
  hashes_.clear();
  slots_.clear();
  rules_.clear();
  meta_.clear();
}

}  // namespace somkb::store
