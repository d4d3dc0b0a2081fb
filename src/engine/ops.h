// SPDX-License-Identifier: BSD-3-Clause
//
// The operator table (op/3, current_op/3), shared by the reader and writer.
//
// Thread safety: lookups take a shared lock, op/3 an exclusive one.
#pragma once

#include <cstdint>
#include <mutex>
#include <shared_mutex>
#include <unordered_map>
#include <vector>

#include "somkb/engine/term.h"

namespace somkb::engine::internal {

enum class OpType : uint8_t { kNone, kXfx, kXfy, kYfx, kFy, kFx, kXf, kYf };

struct OpDef {
  int prefix = 0;  // priority, 0: not a prefix operator
  OpType prefix_type = OpType::kNone;
  int infix = 0;
  OpType infix_type = OpType::kNone;
  int postfix = 0;
  OpType postfix_type = OpType::kNone;
  bool any() const { return prefix || infix || postfix; }
};

struct OpEntry {
  AtomId name;
  int priority;
  OpType type;
};

class OpTable {
 public:
  OpTable();  // the standard SWI-Prolog operator table
  OpTable(const OpTable& other);

  OpDef Lookup(AtomId name) const;
  // Priority 0 removes the definition of that class.
  void Add(AtomId name, int priority, OpType type);
  std::vector<OpEntry> All() const;

 private:
  mutable std::shared_mutex mu_;
  std::unordered_map<AtomId, OpDef> ops_;
};

OpType OpTypeFromAtom(AtomId a);  // kNone if not xfx/xfy/...
AtomId OpTypeAtom(OpType t);
inline bool IsPrefixType(OpType t) { return t == OpType::kFy || t == OpType::kFx; }
inline bool IsPostfixType(OpType t) { return t == OpType::kXf || t == OpType::kYf; }
inline bool IsInfixType(OpType t) {
  return t == OpType::kXfx || t == OpType::kXfy || t == OpType::kYfx;
}

}  // namespace somkb::engine::internal
