// SPDX-License-Identifier: BSD-3-Clause
#include "somkb/store/write_batch.h"

#include "somkb/base/check.h"

namespace somkb::store {

WriteBatch::Ref WriteBatch::Intern(const TermView& term) {
  TermView key = term;
  if (key.kind == TermKind::kLiteral && key.datatype.empty()) {
    key.datatype = key.language.empty() ? vocab::kXsdString : vocab::kRdfLangString;
  }
  auto it = local_index_.find(key);
  if (it != local_index_.end()) return it->second;
  Term owned = key.ToTerm();
  SOMKB_CHECK(local_terms_.size() < kLocalBit);
  Ref ref = static_cast<Ref>(local_terms_.size()) | kLocalBit;
  local_terms_.push_back(owned);
  local_index_.emplace(std::move(owned), ref);
  return ref;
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
  local_terms_.clear();
  local_index_.clear();
  rules_.clear();
  meta_.clear();
}

}  // namespace somkb::store
