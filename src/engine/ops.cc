// SPDX-License-Identifier: BSD-3-Clause
#include "engine/ops.h"

#include <string_view>

#include "engine/atom_table.h"

namespace somkb::engine::internal {

OpType OpTypeFromAtom(AtomId a) {
  std::string_view s = Name(a);
  if (s == "xfx") return OpType::kXfx;
  if (s == "xfy") return OpType::kXfy;
  if (s == "yfx") return OpType::kYfx;
  if (s == "fy") return OpType::kFy;
  if (s == "fx") return OpType::kFx;
  if (s == "xf") return OpType::kXf;
  if (s == "yf") return OpType::kYf;
  return OpType::kNone;
}

AtomId OpTypeAtom(OpType t) {
  switch (t) {
    case OpType::kXfx:
      return Intern("xfx");
    case OpType::kXfy:
      return Intern("xfy");
    case OpType::kYfx:
      return Intern("yfx");
    case OpType::kFy:
      return Intern("fy");
    case OpType::kFx:
      return Intern("fx");
    case OpType::kXf:
      return Intern("xf");
    case OpType::kYf:
      return Intern("yf");
    case OpType::kNone:
      break;
  }
  return Intern("none");
}

OpTable::OpTable() {
  struct Std {
    int p;
    OpType t;
    const char* names;
  };
  static const Std kStd[] = {
      {1200, OpType::kXfx, ":- -->"},
      {1200, OpType::kFx, ":- ?-"},
      {1100, OpType::kXfy, "; |"},
      {1105, OpType::kXfy, "|"},
      {1050, OpType::kXfy, "-> *->"},
      {1000, OpType::kXfy, ","},
      {990, OpType::kXfx, ":="},
      {900, OpType::kFy, "\\+"},
      {700, OpType::kXfx, "= \\= == \\== @< @> @=< @>= =.. is =:= =\\= < > =< >= >:< :< as"},
      {600, OpType::kXfy, ":"},
      {500, OpType::kYfx, "+ - /\\ \\/ xor"},
      {400, OpType::kYfx, "* / // rem mod div << >> divmod rdiv"},
      {200, OpType::kXfx, "**"},
      {200, OpType::kXfy, "^"},
      {200, OpType::kFy, "- + \\"},
      {100, OpType::kYfx, "."},
      {1, OpType::kFx, "$"},
      {1150, OpType::kFx,
       "dynamic discontiguous initialization multifile module_transparent meta_predicate table"},
  };
  for (const Std& s : kStd) {
    std::string_view names = s.names;
    size_t i = 0;
    while (i < names.size()) {
      size_t j = names.find(' ', i);
      if (j == std::string_view::npos) j = names.size();
      Add(Intern(names.substr(i, j - i)), s.p, s.t);
      i = j + 1;
    }
  }
}

OpTable::OpTable(const OpTable& other) {
  std::shared_lock lock(other.mu_);
  ops_ = other.ops_;
}

OpDef OpTable::Lookup(AtomId name) const {
  std::shared_lock lock(mu_);
  auto it = ops_.find(name);
  return it == ops_.end() ? OpDef{} : it->second;
}

void OpTable::Add(AtomId name, int priority, OpType type) {
  PinAtom(name);  // the table outlives the query that called op/3
  std::unique_lock lock(mu_);
  OpDef& d = ops_[name];
  if (IsPrefixType(type)) {
    d.prefix = priority;
    d.prefix_type = priority ? type : OpType::kNone;
  } else if (IsInfixType(type)) {
    d.infix = priority;
    d.infix_type = priority ? type : OpType::kNone;
  } else if (IsPostfixType(type)) {
    d.postfix = priority;
    d.postfix_type = priority ? type : OpType::kNone;
  }
}

std::vector<OpEntry> OpTable::All() const {
  std::shared_lock lock(mu_);
  std::vector<OpEntry> out;
  for (const auto& [name, d] : ops_) {
    if (d.prefix) out.push_back({name, d.prefix, d.prefix_type});
    if (d.infix) out.push_back({name, d.infix, d.infix_type});
    if (d.postfix) out.push_back({name, d.postfix, d.postfix_type});
  }
  return out;
}

}  // namespace somkb::engine::internal
