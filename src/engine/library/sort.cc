// SPDX-License-Identifier: BSD-3-Clause
//
// Sorting builtins on the standard order of terms: msort/2 (keeps
// duplicates), sort/2 (removes them), sort/4 (on a key argument, ascending
// or descending, with or without duplicates) and keysort/2 (stable on the
// keys of Key-Value pairs). predsort/3 is Prolog (lists.pl).
#include <algorithm>
#include <vector>

#include "engine/library/library_internal.h"
#include "engine/library/text.h"
#include "engine/term_copy.h"

namespace somkb::engine::library {
namespace {

// ISO: the output must be a list or a partial list.
void CheckOutputList(CallContext& c, TermRef out) {
  if (WalkList(out, nullptr) == ListShape::kNotList) c.ThrowTypeError("list", out);
}

// The stable order of `keys` in the standard order (reversed when
// descending; equal keys keep their input order either way). Lists of only
// integers, the common case in knowledge-base queries, sort on their values
// without the general comparison.
std::vector<size_t> SortedOrder(CallContext& c, const std::vector<TermRef>& keys, bool descending) {
  // The index, a stable sort's buffer and the output list's cells.
  internal::ChargeBytes(keys.size() * (2 * sizeof(size_t) + sizeof(TermRef) + 48));
  std::vector<size_t> idx(keys.size());
  for (size_t i = 0; i < idx.size(); ++i) idx[i] = i;
  const bool ints =
      std::all_of(keys.begin(), keys.end(), [](const TermRef& k) { return k.IsInt(); });
  if (ints) {
    // (value, position) pairs in lexicographic order are the stable order;
    // sorting them in place beats a stable sort through an index.
    std::vector<std::pair<int64_t, size_t>> v(keys.size());
    for (size_t i = 0; i < v.size(); ++i) v[i] = {keys[i].IntValue(), i};
    if (descending) {
      std::sort(v.begin(), v.end(), [](const auto& a, const auto& b) {
        internal::PollWork();
        return a.first != b.first ? a.first > b.first : a.second < b.second;
      });
    } else {
      std::sort(v.begin(), v.end(), [](const auto& a, const auto& b) {
        internal::PollWork();
        return a < b;
      });
    }
    for (size_t i = 0; i < v.size(); ++i) idx[i] = v[i].second;
  } else {
    std::stable_sort(idx.begin(), idx.end(), [&](size_t a, size_t b) {
      internal::PollWork(4);
      const int r = c.Compare(keys[a], keys[b]);
      return descending ? r > 0 : r < 0;
    });
  }
  return idx;
}

// `items` in the order of their keys; with `dedupe`, of a run of equal keys
// only the first in input order is kept.
std::vector<TermRef> SortByKeys(CallContext& c,
                                const std::vector<TermRef>& items,
                                const std::vector<TermRef>& keys,
                                bool descending,
                                bool dedupe) {
  const std::vector<size_t> idx = SortedOrder(c, keys, descending);
  std::vector<TermRef> out;
  out.reserve(idx.size());
  if (!dedupe) {
    for (size_t i : idx) out.push_back(items[i]);
  } else if (!idx.empty()) {
    out.push_back(items[idx[0]]);
    size_t last = idx[0];
    for (size_t k = 1; k < idx.size(); ++k) {
      if (c.Compare(keys[last], keys[idx[k]]) != 0) {
        out.push_back(items[idx[k]]);
        last = idx[k];
      }
    }
  }
  return out;
}

bool SortImpl(CallContext& c, bool dedupe) {
  std::vector<TermRef> items = ProperList(c, c.Arg(0));
  CheckOutputList(c, c.Arg(1));
  return c.UnifyArg(1, c.MakeList(SortByKeys(c, items, items, false, dedupe)));
}

bool MSort(CallContext& c) { return SortImpl(c, false); }
bool Sort2(CallContext& c) { return SortImpl(c, true); }

bool KeySort(CallContext& c) {
  std::vector<TermRef> items = ProperList(c, c.Arg(0));
  CheckOutputList(c, c.Arg(1));
  std::vector<TermRef> keys;
  keys.reserve(items.size());
  for (TermRef e : items) {
    if (e.IsVar()) c.ThrowInstantiationError();
    if (!e.IsCompound() || e.Arity() != 2 || e.Name() != "-") c.ThrowTypeError("pair", e);
    keys.push_back(e.Arg(0));
  }
  return c.UnifyArg(1, c.MakeList(SortByKeys(c, items, keys, false, false)));
}

// sort(+Key, +Order, +List, -Sorted)
bool Sort4(CallContext& c) {
  TermRef key_t = c.Arg(0);
  TermRef order_t = c.Arg(1);
  if (key_t.IsVar() || order_t.IsVar()) c.ThrowInstantiationError();
  if (!key_t.IsInt()) c.ThrowTypeError("integer", key_t);
  if (key_t.IntValue() < 0) c.ThrowDomainError("not_less_than_zero", key_t);
  if (!order_t.IsAtom()) c.ThrowTypeError("atom", order_t);
  std::string_view order = order_t.AtomText();
  bool descending, dedupe;
  if (order == "@<") {
    descending = false, dedupe = true;
  } else if (order == "@=<") {
    descending = false, dedupe = false;
  } else if (order == "@>") {
    descending = true, dedupe = true;
  } else if (order == "@>=") {
    descending = true, dedupe = false;
  } else {
    c.ThrowDomainError("order", order_t);
  }
  const uint32_t key = static_cast<uint32_t>(key_t.IntValue());
  std::vector<TermRef> items = ProperList(c, c.Arg(2));
  CheckOutputList(c, c.Arg(3));
  std::vector<TermRef> keys;
  keys.reserve(items.size());
  for (TermRef e : items) {
    if (key == 0) {
      keys.push_back(e);
      continue;
    }
    if (e.IsVar()) c.ThrowInstantiationError();
    if (!e.IsCompound()) c.ThrowTypeError("compound", e);
    if (e.Arity() < key) c.ThrowTypeError("compound", e);
    keys.push_back(e.Arg(key - 1));
  }
  std::vector<TermRef> out = SortByKeys(c, items, keys, descending, dedupe);
  return c.UnifyArg(3, c.MakeList(out));
}

}  // namespace

void RegisterSortBuiltins(BuiltinRegistry& r) {
  r.AddDet("msort", 2, MSort);
  r.AddDet("sort", 2, Sort2);
  r.AddDet("sort", 4, Sort4);
  r.AddDet("keysort", 2, KeySort);
}

}  // namespace somkb::engine::library
