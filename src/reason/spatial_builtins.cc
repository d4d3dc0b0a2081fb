// SPDX-License-Identifier: BSD-3-Clause
//
// Perception, pose, dimension, unit and spatial-relation predicates:
//   somkb_now(-T)                      the query's reference time (seconds)
//   somkb_spatial(+Rel, ?A, ?B, +T, +Sem)  Rel one of the functor names of
//                                      spatial.h, Sem oriented | aabb | default
//   object_detection(?Obj, +T, ?D)     D is the perception of Obj valid at T:
//                                      start(D) =< T < start(next perception)
//   latest_detection_of_instance(+Obj, -D)
//   object_pose_at_time(?Obj, +T, -Pose)   Pose: 16 numbers, row-major
//   object_extents(+Obj, -Depth, -Width, -Height)  numbers in metres (x, y, z
//                                      extents); KnowRob's object_dimensions/4
//                                      (kb/objects.pl) gives the literals' atoms
//   somkb_si_value(+Literal, -Number)  a literal read as a number in SI units
//   convert_to_unit(+Literal, +Unit, -Value)  Literal in another unit (QUDT IRI)
//   perceive(+Obj, +Pose, +T)          records a perception (Pose: 16 numbers,
//                                      or [X,Y,Z]-[QX,QY,QZ,QW], or
//                                      pose([X,Y,Z],[QX,QY,QZ,QW]))
// T is a number of seconds, a TimePoint IRI (timepoint_<seconds>) or `now`.
#include <algorithm>
#include <cmath>

#include "reason/kb_internal.h"

namespace somkb::reason::internal {
using geometry::OrientedBox;
using geometry::RelationFromName;
using geometry::Semantics;
using geometry::WorldState;

namespace {

using engine::CallContext;
using engine::Outcome;
using engine::TermRef;

struct Pairs {
  std::vector<std::pair<uint64_t, uint64_t>> rows;  // store ids
  // Or the rows as atoms (spatial answers: objects of a world state).
  std::shared_ptr<const SpatialAtoms::AtomPairs> atoms;
  int arg_a = -1, arg_b = -1;
  size_t pos = 0;
  size_t size() const { return atoms ? atoms->size() : rows.size(); }
};

Outcome EmitPairs(CallContext& ctx, Pairs& r) {
  if (r.pos >= r.size()) return Outcome::kFail;
  const size_t i = r.pos++;
  auto term = [&](int side) {
    if (r.atoms) return ctx.MakeAtom((*r.atoms)[i][static_cast<size_t>(side)]);
    return ToProlog(ctx, static_cast<TermId>(side == 0 ? r.rows[i].first : r.rows[i].second));
  };
  if (r.arg_a >= 0 && !ctx.UnifyArg(static_cast<uint32_t>(r.arg_a), term(0))) {
    return Outcome::kFail;
  }
  if (r.arg_b >= 0 && !ctx.UnifyArg(static_cast<uint32_t>(r.arg_b), term(1))) {
    return Outcome::kFail;
  }
  return r.pos < r.size() ? Outcome::kRetry : Outcome::kTrue;
}

Outcome StartPairs(CallContext& ctx, Pairs rows) {
  if (rows.size() == 0) return Outcome::kFail;
  ctx.redo_state() = std::move(rows);
  return EmitPairs(ctx, std::any_cast<Pairs&>(ctx.redo_state()));
}

Semantics SemanticsArg(CallContext& ctx, TermRef t) {
  if (t.IsAtom()) {
    if (t.AtomText() == "oriented") return Semantics::kOriented;
    if (t.AtomText() == "aabb") return Semantics::kKnowRobAabb;
    if (t.AtomText() == "default") return State(ctx).semantics;
  }
  if (t.IsVar()) ctx.ThrowInstantiationError();
  ctx.ThrowDomainError("spatial_semantics", t);
}

// The world state the query sees at time T.
std::shared_ptr<const WorldState> World(CallContext& ctx, double t, Semantics sem) {
  return State(ctx).derived->WorldAt(t, sem);
}

Outcome Spatial(CallContext& ctx) {
  if (!ctx.first_call()) return EmitPairs(ctx, std::any_cast<Pairs&>(ctx.redo_state()));
  TermRef name = ctx.Arg(0);
  if (name.IsVar()) ctx.ThrowInstantiationError();
  if (!name.IsAtom()) ctx.ThrowTypeError("atom", name);
  auto rel = RelationFromName(name.AtomText());
  if (!rel) ctx.ThrowDomainError("spatial_relation", name);
  const double t = TimeArg(ctx, ctx.Arg(3));
  const Semantics sem = SemanticsArg(ctx, ctx.Arg(4));
  bool unknown = false;
  auto a = ResourceId(ctx, ctx.Arg(1), &unknown);
  auto b = ResourceId(ctx, ctx.Arg(2), &unknown);
  if (unknown) return Outcome::kFail;
  auto world = World(ctx, t, sem);
  if (a && b) return world->Holds(*rel, *a, *b) ? Outcome::kTrue : Outcome::kFail;
  Pairs rows;
  if (a || b) {
    std::vector<uint64_t> others;
    world->Related(*rel, a ? *a : *b, /*known_is_first=*/a.has_value(), &others);
    rows.arg_a = a ? -1 : 1;
    rows.arg_b = a ? 2 : -1;
    QueryState& qs = State(ctx);
    std::vector<engine::AtomId> atoms;
    if (qs.kb->spatial_atoms().Atoms(qs.snap, others, &atoms)) {
      // Only the unbound side is unified: the known one's slot stays 0.
      auto pairs = std::make_shared<SpatialAtoms::AtomPairs>();
      pairs->reserve(atoms.size());
      for (engine::AtomId o : atoms) {
        pairs->push_back(a ? std::array<engine::AtomId, 2>{0, o}
                           : std::array<engine::AtomId, 2>{o, 0});
      }
      rows.atoms = std::move(pairs);
    } else {
      for (uint64_t o : others) rows.rows.emplace_back(a ? *a : o, a ? o : *b);
    }
  } else {
    // The same variable twice (holds(in_ContGeneric(X, X))) never holds.
    if (ctx.Compare(ctx.Arg(1), ctx.Arg(2)) == 0) return Outcome::kFail;
    QueryState& qs = State(ctx);
    rows.atoms = qs.kb->spatial_atoms().AllPairs(world, *rel, qs.snap);
    if (!rows.atoms) world->AllPairs(*rel, &rows.rows);
    rows.arg_a = 1;
    rows.arg_b = 2;
  }
  return StartPairs(ctx, std::move(rows));
}

bool Now(CallContext& ctx) { return ctx.UnifyArg(0, ctx.MakeFloat(State(ctx).now)); }

TermRef PoseList(CallContext& ctx, const std::array<double, 16>& m) {
  std::vector<TermRef> items;
  items.reserve(16);
  for (double v : m) items.push_back(ctx.MakeFloat(v));
  return ctx.MakeList(items);
}

// object_detection(?Obj, +T, ?D) and object_pose_at_time(?Obj, +T, -Pose).
Outcome DetectionAt(CallContext& ctx, bool pose) {
  if (!ctx.first_call()) return EmitPairs(ctx, std::any_cast<Pairs&>(ctx.redo_state()));
  QueryState& qs = State(ctx);
  const double t = TimeArg(ctx, ctx.Arg(1));
  bool unknown = false;
  auto obj = ResourceId(ctx, ctx.Arg(0), &unknown);
  if (unknown) return Outcome::kFail;
  const PerceptionTimeline& tl = qs.derived->perceptions().timeline;
  if (obj) {
    const Detection* d = tl.At(*obj, t);
    if (d == nullptr) return Outcome::kFail;
    TermRef out = pose ? PoseList(ctx, d->pose) : ToProlog(ctx, static_cast<TermId>(d->perception));
    return ctx.UnifyArg(2, out) ? Outcome::kTrue : Outcome::kFail;
  }
  if (pose) {
    // Poses are not store terms: enumerate objects, one pose per solution.
    ctx.ThrowInstantiationError();
  }
  Pairs rows;
  tl.ForEachObject([&](uint64_t o, const std::vector<Detection>&) {
    if (const Detection* d = tl.At(o, t)) rows.rows.emplace_back(o, d->perception);
  });
  rows.arg_a = 0;
  rows.arg_b = 2;
  return StartPairs(ctx, std::move(rows));
}

bool LatestDetection(CallContext& ctx) {
  QueryState& qs = State(ctx);
  bool unknown = false;
  auto obj = ResourceId(ctx, ctx.Arg(0), &unknown);
  if (!obj) ctx.ThrowInstantiationError();
  if (unknown) return false;
  const Detection* d = qs.derived->perceptions().timeline.Latest(*obj);
  return d != nullptr && ctx.UnifyArg(1, ToProlog(ctx, static_cast<TermId>(d->perception)));
}

bool Dimensions(CallContext& ctx) {
  QueryState& qs = State(ctx);
  bool unknown = false;
  auto obj = ResourceId(ctx, ctx.Arg(0), &unknown);
  if (!obj) ctx.ThrowInstantiationError();
  if (unknown) return false;
  const Eigen::Vector3d* dims = qs.derived->perceptions().dims.Find(*obj);
  if (dims == nullptr || !dims->allFinite()) return false;
  return ctx.UnifyArg(1, ctx.MakeFloat(dims->x())) && ctx.UnifyArg(2, ctx.MakeFloat(dims->y())) &&
         ctx.UnifyArg(3, ctx.MakeFloat(dims->z()));
}

// A literal argument as (value, unit IRI or "" for SI / plain numbers).
std::pair<double, std::string> LiteralArg(CallContext& ctx, TermRef t) {
  if (t.IsVar()) ctx.ThrowInstantiationError();
  if (t.IsNumber()) return {t.NumberValue(), ""};
  auto number_of = [&](TermRef v) -> double {
    if (v.IsNumber()) return v.NumberValue();
    std::string text = v.IsAtom() ? std::string(v.AtomText()) : v.IsString() ? v.StringValue() : "";
    char* end = nullptr;
    const double x = std::strtod(text.c_str(), &end);
    if (text.empty() || end != text.c_str() + text.size()) ctx.ThrowTypeError("number", v);
    return x;
  };
  if (t.IsCompound() && t.Name() == "literal" && t.Arity() == 1) {
    TermRef v = t.Arg(0);
    if (v.IsCompound() && v.Name() == "type" && v.Arity() == 2) {
      auto unit = ResourceArg(ctx, v.Arg(0));
      if (!unit) ctx.ThrowInstantiationError();
      const double x = number_of(v.Arg(1));
      // xsd numeric datatypes are plain numbers (SI).
      if (unit->rfind("http://www.w3.org/2001/XMLSchema#", 0) == 0) return {x, ""};
      return {x, *unit};
    }
    return {number_of(v), ""};
  }
  ctx.ThrowTypeError("rdf_literal", t);
}

bool SiValue(CallContext& ctx) {
  QueryState& qs = State(ctx);
  auto [value, unit] = LiteralArg(ctx, ctx.Arg(0));
  if (!unit.empty()) {
    auto si = qs.derived->units.ToSi(value, unit);
    if (!si.ok()) ctx.ThrowExistenceError("unit", ctx.MakeAtom(unit));
    value = *si;
  }
  return ctx.UnifyArg(1, ctx.MakeFloat(value));
}

bool ConvertToUnit(CallContext& ctx) {
  QueryState& qs = State(ctx);
  auto [value, unit] = LiteralArg(ctx, ctx.Arg(0));
  auto target = ResourceArg(ctx, ctx.Arg(1));
  if (!target) ctx.ThrowInstantiationError();
  const UnitTable& units = qs.derived->units;
  if (units.Find(*target) == nullptr) ctx.ThrowExistenceError("unit", ctx.Arg(1));
  Result<double> out =
      unit.empty() ? units.FromSi(value, *target) : units.Convert(value, unit, *target);
  if (!out.ok()) {
    if (out.status().code() == StatusCode::kNotFound) {
      ctx.ThrowExistenceError("unit", ctx.MakeAtom(unit));
    }
    ctx.ThrowDomainError("compatible_unit", ctx.Arg(1));
  }
  return ctx.UnifyArg(2, ctx.MakeFloat(*out));
}

std::vector<double> NumberList(CallContext& ctx, TermRef list) {
  std::vector<double> out;
  TermRef t = list;
  while (t.IsListCell()) {
    TermRef h = t.Arg(0);
    if (h.IsVar()) ctx.ThrowInstantiationError();
    if (!h.IsNumber()) ctx.ThrowTypeError("number", h);
    out.push_back(h.NumberValue());
    t = t.Arg(1);
  }
  if (t.IsVar()) ctx.ThrowInstantiationError();
  if (!t.IsNil()) ctx.ThrowTypeError("list", list);
  return out;
}

std::array<double, 16> PoseArg(CallContext& ctx, TermRef pose) {
  std::vector<double> t, q;
  if (pose.IsCompound() && pose.Arity() == 2 && (pose.Name() == "-" || pose.Name() == "pose")) {
    t = NumberList(ctx, pose.Arg(0));
    q = NumberList(ctx, pose.Arg(1));
  } else {
    std::vector<double> m = NumberList(ctx, pose);
    if (m.size() == 16) {
      std::array<double, 16> out{};
      std::copy(m.begin(), m.end(), out.begin());
      return out;
    }
    if (m.size() == 7) {
      t.assign(m.begin(), m.begin() + 3);
      q.assign(m.begin() + 3, m.end());
    }
  }
  if (t.size() != 3 || q.size() != 4) ctx.ThrowDomainError("pose", pose);
  const Eigen::Quaterniond quat(q[3], q[0], q[1], q[2]);
  if (quat.norm() < 1e-9) ctx.ThrowDomainError("unit_quaternion", pose);
  const OrientedBox box = OrientedBox::FromTranslationQuaternion(
      Eigen::Vector3d(t[0], t[1], t[2]), quat, Eigen::Vector3d::Zero(), false);
  std::array<double, 16> out{};
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) out[static_cast<size_t>(4 * r + c)] = box.pose.matrix()(r, c);
  }
  return out;
}

bool Perceive(CallContext& ctx) {
  QueryState& qs = State(ctx);
  qs.RefuseWrite(ctx, "perceive", 3);
  auto obj = ResourceArg(ctx, ctx.Arg(0));
  if (!obj) ctx.ThrowInstantiationError();
  const std::array<double, 16> pose = PoseArg(ctx, ctx.Arg(1));
  const double t = TimeArg(ctx, ctx.Arg(2));
  Result<std::string> d = qs.kb->PerceiveImpl(*obj, pose, t);
  if (!d.ok()) ctx.ThrowResourceError("rdf_store: " + d.status().message());
  qs.Refresh();
  return true;
}

}  // namespace

std::optional<engine::AtomId> SpatialAtoms::Atom(const store::Snapshot& snap, TermId id) {
  {
    std::shared_lock lock(atoms_mu_);
    auto it = atoms_.find(id);
    if (it != atoms_.end()) return it->second;
  }
  const store::TermView v = snap.Get(id);
  if (v.is_literal()) return std::nullopt;
  const engine::AtomId atom = engine::InternAtom(
      v.kind == store::TermKind::kBlank ? "_:" + std::string(v.value) : std::string(v.value));
  std::unique_lock lock(atoms_mu_);
  atoms_.emplace(id, atom);
  return atom;
}

bool SpatialAtoms::Atoms(const store::Snapshot& snap,
                         const std::vector<uint64_t>& ids,
                         std::vector<engine::AtomId>* out) {
  out->assign(ids.size(), 0);
  std::vector<size_t> missing;
  {
    std::shared_lock lock(atoms_mu_);
    for (size_t i = 0; i < ids.size(); ++i) {
      auto it = atoms_.find(static_cast<TermId>(ids[i]));
      if (it != atoms_.end()) {
        (*out)[i] = it->second;
      } else {
        missing.push_back(i);
      }
    }
  }
  for (size_t i : missing) {
    std::optional<engine::AtomId> atom = Atom(snap, static_cast<TermId>(ids[i]));
    if (!atom) return false;
    (*out)[i] = *atom;
  }
  return true;
}

std::shared_ptr<const SpatialAtoms::AtomPairs> SpatialAtoms::AllPairs(
    const std::shared_ptr<const WorldState>& world,
    geometry::Relation relation,
    const store::Snapshot& snap) {
  {
    std::lock_guard<std::mutex> lock(kept_mu_);
    for (auto it = kept_.begin(); it != kept_.end(); ++it) {
      // The weak pointer tells a state kept here from a new one at its address.
      if (it->key != world.get() || it->relation != relation || it->world.lock() != world) continue;
      std::shared_ptr<const AtomPairs> pairs = it->pairs;
      if (it != kept_.begin()) {
        Kept hit = std::move(*it);
        kept_.erase(it);
        kept_.push_front(std::move(hit));
      }
      return pairs;
    }
  }
  std::vector<std::pair<uint64_t, uint64_t>> ids;
  world->AllPairs(relation, &ids);
  // Each object's atom looked up once, not once per pair it is in.
  std::vector<uint64_t> objects;
  objects.reserve(2 * ids.size());
  for (const auto& [a, b] : ids) {
    objects.push_back(a);
    objects.push_back(b);
  }
  std::sort(objects.begin(), objects.end());
  objects.erase(std::unique(objects.begin(), objects.end()), objects.end());
  std::vector<engine::AtomId> atoms;
  if (!Atoms(snap, objects, &atoms)) return nullptr;
  auto atom_of = [&](uint64_t o) {
    return atoms[static_cast<size_t>(std::lower_bound(objects.begin(), objects.end(), o) -
                                     objects.begin())];
  };
  auto pairs = std::make_shared<AtomPairs>();
  pairs->reserve(ids.size());
  for (const auto& [a, b] : ids) pairs->push_back({atom_of(a), atom_of(b)});
  // As WorldState keeps its own pairs: loose relations' millions are not kept.
  if (pairs->size() <= std::max<size_t>(100'000, 8 * world->size())) {
    std::lock_guard<std::mutex> lock(kept_mu_);
    std::erase_if(kept_, [](const Kept& k) { return k.world.expired(); });
    kept_.push_front(Kept{world, world.get(), relation, pairs});
    if (kept_.size() > kKept) kept_.pop_back();
  }
  return pairs;
}

size_t SpatialAtoms::cached_pairs() const {
  std::lock_guard<std::mutex> lock(kept_mu_);
  return kept_.size();
}

double TimeArg(CallContext& ctx, TermRef t) {
  if (t.IsVar()) ctx.ThrowInstantiationError();
  if (t.IsNumber()) return t.NumberValue();
  if (t.IsAtom() && t.AtomText() == "now") return State(ctx).now;
  auto iri = ResourceArg(ctx, t);
  if (auto secs = TimeFromIri(*iri)) return *secs;
  ctx.ThrowTypeError("time_point", t);
}

void RegisterSpatialBuiltins(engine::Engine& e) {
  e.RegisterDet("somkb_now", 1, Now);
  e.RegisterNondet("somkb_spatial", 5, Spatial);
  e.RegisterNondet("object_detection", 3, [](CallContext& c) { return DetectionAt(c, false); });
  e.RegisterNondet("object_pose_at_time", 3, [](CallContext& c) { return DetectionAt(c, true); });
  e.RegisterDet("latest_detection_of_instance", 2, LatestDetection);
  e.RegisterDet("object_extents", 4, Dimensions);
  e.RegisterDet("somkb_si_value", 2, SiValue);
  e.RegisterDet("convert_to_unit", 3, ConvertToUnit);
  e.RegisterDet("perceive", 3, Perceive);
}

}  // namespace somkb::reason::internal
