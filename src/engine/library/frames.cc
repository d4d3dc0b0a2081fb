// SPDX-License-Identifier: BSD-3-Clause
//
// prolog_current_frame/1 and prolog_frame_attribute/3 over the solver's
// continuation: a frame is a clause activation that still has goals to run
// (Machine::ClauseFrames). Frames are numbered from the outermost (1), so a
// number stays valid while the clause that took it runs. KnowRob's
// has_to_work/2 reads its caller's goal this way to name it in an error.
#include <vector>

#include "engine/atom_table.h"
#include "engine/library/library_internal.h"
#include "engine/machine.h"

namespace somkb::engine::library {
namespace {

using Frames = std::vector<std::pair<const internal::Clause*, uint64_t>>;

bool CurrentFrame(CallContext& c) {
  Frames f = c.machine()->ClauseFrames();
  if (f.empty()) return false;
  return c.UnifyArg(0, c.MakeInt(static_cast<int64_t>(f.size())));
}

bool FrameAttribute(CallContext& c) {
  TermRef frame = c.Arg(0), key = c.Arg(1);
  if (frame.IsVar() || key.IsVar()) c.ThrowInstantiationError();
  if (!frame.IsInt()) c.ThrowTypeError("frame_reference", frame);
  if (!key.IsAtom() && !key.IsCompound()) c.ThrowDomainError("frame_attribute", key);
  internal::Machine& m = *c.machine();
  Frames f = m.ClauseFrames();
  int64_t id = frame.IntValue();
  if (id < 1 || id > static_cast<int64_t>(f.size())) c.ThrowExistenceError("frame", frame);
  const auto& [clause, env] = f[f.size() - static_cast<size_t>(id)];
  std::string_view k = key.IsAtom() ? key.AtomText() : key.Name();
  if (k == "parent") {
    if (id == 1) return false;  // the query's own goal has no clause frame above it
    return c.UnifyArg(2, c.MakeInt(id - 1));
  }
  if (k == "level") return c.UnifyArg(2, c.MakeInt(id));
  const internal::Predicate* p = clause->pred;
  if (k == "predicate_indicator") {
    if (p == nullptr) return false;
    TermRef pi[2] = {c.MakeAtom(p->name), c.MakeInt(p->arity)};
    TermRef ind = c.MakeCompound("/", pi);
    TermRef q[2] = {c.MakeAtom("user"), ind};
    return c.UnifyArg(2, c.MakeCompound(":", q));
  }
  if (k == "goal") {
    if (env == internal::kNone && clause->num_vars > 0) return false;
    internal::Cell head = m.BuildTemplate(*clause, clause->head, env);
    return c.UnifyArg(2, TermRef(&m.heap(), head));
  }
  if (k == "clause") return false;  // clause references are not kept
  if (k == "has_alternatives" || k == "hidden" || k == "skipped")
    return c.UnifyArg(2, c.MakeAtom("false"));
  c.ThrowDomainError("frame_attribute", key);
}

}  // namespace

void RegisterFrameBuiltins(BuiltinRegistry& r) {
  r.AddDet("prolog_current_frame", 1, CurrentFrame);
  r.AddDet("prolog_frame_attribute", 3, FrameAttribute);
}

}  // namespace somkb::engine::library
