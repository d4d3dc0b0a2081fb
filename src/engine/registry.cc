// SPDX-License-Identifier: BSD-3-Clause
#include <utility>

#include "somkb/engine/builtin.h"

namespace somkb::engine {

void BuiltinRegistry::AddDet(std::string_view name, uint32_t arity, DetFn fn) {
  for (Entry& e : entries_) {
    if (e.name == name && e.arity == arity) {
      e.det = std::move(fn);
      e.nondet = nullptr;
      return;
    }
  }
  entries_.push_back(Entry{std::string(name), arity, std::move(fn), nullptr});
}

void BuiltinRegistry::AddNondet(std::string_view name, uint32_t arity, NondetFn fn) {
  for (Entry& e : entries_) {
    if (e.name == name && e.arity == arity) {
      e.det = nullptr;
      e.nondet = std::move(fn);
      return;
    }
  }
  entries_.push_back(Entry{std::string(name), arity, nullptr, std::move(fn)});
}

}  // namespace somkb::engine
