// SPDX-License-Identifier: BSD-3-Clause
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <deque>
#include <limits>

#include "reason/kb_internal.h"
#include "somkb/som/reader.h"

namespace somkb::reason::internal {
using geometry::OrientedBox;
using geometry::Semantics;
using geometry::WorldState;

namespace {

using store::Quad;
using store::QuadPattern;

using som::vocab::kOwl;
using som::vocab::kQudt;
using som::vocab::kRdfs;
using som::vocab::kRdfType;

std::optional<TermId> Iri(const store::Snapshot& snap, std::string_view a, std::string_view b) {
  return snap.LookupIri(std::string(a) + std::string(b));
}

// Calls fn(s, o) for every quad with predicate ns+local, in every graph.
template <typename Fn>
void ForEach(const store::Snapshot& snap, std::string_view ns, std::string_view local, Fn fn) {
  auto p = Iri(snap, ns, local);
  if (!p) return;
  snap.Scan(QuadPattern{.p = *p}, [&](const Quad& q) {
    fn(q.s, q.o);
    return true;
  });
}

void AddEdge(std::unordered_map<TermId, std::vector<TermId>>* down,
             std::unordered_map<TermId, std::vector<TermId>>* up,
             TermId child,
             TermId parent) {
  (*down)[parent].push_back(child);
  (*up)[child].push_back(parent);
}

}  // namespace

Schema::Schema(const store::Snapshot& snap) {
  ForEach(snap, kRdfs, "subClassOf", [&](TermId s, TermId o) {
    if (snap.Get(o).is_iri()) AddEdge(&sub_classes, &super_classes, s, o);
  });
  ForEach(snap, kRdfs, "subPropertyOf", [&](TermId s, TermId o) {
    if (snap.Get(o).is_iri()) AddEdge(&sub_props, &super_props, s, o);
  });
  ForEach(snap, kOwl, "inverseOf", [&](TermId s, TermId o) {
    inverse_of[s].push_back(o);
    inverse_of[o].push_back(s);
  });
  if (auto type = snap.LookupIri(kRdfType)) {
    if (auto t = Iri(snap, kOwl, "TransitiveProperty")) {
      snap.Scan(QuadPattern{.p = *type, .o = *t}, [&](const Quad& q) {
        transitive.insert(q.s);
        return true;
      });
    }
    if (auto t = Iri(snap, kOwl, "SymmetricProperty")) {
      snap.Scan(QuadPattern{.p = *type, .o = *t}, [&](const Quad& q) {
        symmetric.insert(q.s);
        return true;
      });
    }
  }
  // KnowRob computables: ?c computable:target P ; computable:command "pred".
  auto command = Iri(snap, kComputable, "command");
  ForEach(snap, kComputable, "target", [&](TermId c, TermId target) {
    if (!command) return;
    snap.Scan(QuadPattern{.s = c, .p = *command}, [&](const Quad& q) {
      std::string cmd(snap.Get(q.o).value);
      // KnowRob sometimes module-qualifies commands (comp_spatial:in_ContGeneric).
      if (auto colon = cmd.rfind(':'); colon != std::string::npos) cmd = cmd.substr(colon + 1);
      auto& list = computables[target];
      if (std::find(list.begin(), list.end(), cmd) == list.end()) list.push_back(cmd);
      return true;
    });
  });
  // Units: every ?u qudt:conversionMultiplier M.
  auto offset = Iri(snap, kQudt, "conversionOffset");
  auto kind = Iri(snap, kQudt, "quantityKind");
  ForEach(snap, kQudt, "conversionMultiplier", [&](TermId u, TermId m) {
    auto mult = snap.Get(m).AsDouble();
    if (!mult) return;
    UnitInfo info;
    info.iri = std::string(snap.Get(u).value);
    info.multiplier = *mult;
    if (offset) {
      snap.Scan(QuadPattern{.s = u, .p = *offset}, [&](const Quad& q) {
        info.offset = snap.Get(q.o).AsDouble().value_or(0.0);
        return false;
      });
    }
    if (kind) {
      snap.Scan(QuadPattern{.s = u, .p = *kind}, [&](const Quad& q) {
        info.quantity_kind = std::string(snap.Get(q.o).value);
        return false;
      });
    }
    units.Add(std::move(info));
  });
}

Derived::Derived(const store::Snapshot& snap) : Derived(snap, std::make_shared<Schema>(snap)) {}

Derived::Derived(const store::Snapshot& snap, std::shared_ptr<const Schema> schema)
    : sub_classes(schema->sub_classes),
      super_classes(schema->super_classes),
      sub_props(schema->sub_props),
      super_props(schema->super_props),
      inverse_of(schema->inverse_of),
      transitive(schema->transitive),
      symmetric(schema->symmetric),
      computables(schema->computables),
      units(schema->units),
      snap_(snap),
      version_(snap.version()),
      schema_(std::move(schema)) {}

std::vector<TermId> Derived::Down(const std::unordered_map<TermId, std::vector<TermId>>& edges,
                                  TermId start) const {
  std::vector<TermId> out{start};
  std::unordered_set<TermId> seen{start};
  for (size_t i = 0; i < out.size(); ++i) {
    auto it = edges.find(out[i]);
    if (it == edges.end()) continue;
    for (TermId next : it->second) {
      if (seen.insert(next).second) out.push_back(next);
    }
  }
  return out;
}

namespace {

using Role = som::PerceptionReader::Role;
using Input = som::PerceptionReader::Input;

// Dimensions in metres (unit-typed literals converted, plain numbers SI).
som::PerceptionReader::ToSi SiOf(const UnitTable& units) {
  return [&units](double value, std::string_view datatype) {
    if (datatype.empty() || units.Find(datatype) == nullptr) return std::optional<double>();
    Result<double> si = units.ToSi(value, datatype);
    return si.ok() ? std::optional<double>(*si) : std::nullopt;
  };
}

// What the perception reader knows of one object.
struct ObjectState {
  std::vector<Detection> detections;  // sorted as the timeline sorts them
  std::optional<Eigen::Vector3d> dims;
  bool touch_only = false;
};

// The reader's inputs with their predicate (and required object) ids in one snapshot.
struct InputIds {
  struct Resolved {
    const Input* input;
    std::optional<TermId> object;  // set when the input requires this object
  };
  std::unordered_map<TermId, std::vector<Resolved>> by_predicate;
  std::vector<std::pair<const Input*, TermId>> of_role(Role role) const {
    std::vector<std::pair<const Input*, TermId>> out;
    for (const auto& [p, list] : by_predicate) {
      for (const Resolved& r : list) {
        if (r.input->role == role) out.emplace_back(r.input, p);
      }
    }
    return out;
  }
  explicit InputIds(const store::Snapshot& snap) {
    for (const Input& in : som::PerceptionReader::Inputs()) {
      auto p = snap.LookupIri(in.predicate);
      if (!p) continue;
      Resolved r{&in, std::nullopt};
      if (!in.object.empty()) {
        auto o = snap.LookupIri(in.object);
        if (!o) continue;
        r.object = *o;
      }
      by_predicate[*p].push_back(r);
    }
  }
};

// Feeds `reader` every statement of `subject` that an input of `role` reads.
void FeedSubject(const store::Snapshot& snap,
                 const InputIds& ids,
                 Role role,
                 TermId subject,
                 som::PerceptionReader* reader,
                 std::vector<TermId>* objects = nullptr) {
  for (const auto& [p, list] : ids.by_predicate) {
    for (const InputIds::Resolved& r : list) {
      if (r.input->role != role) continue;
      QuadPattern pat{.s = subject, .p = p};
      if (r.object) pat.o = *r.object;
      snap.Scan(pat, [&](const Quad& q) {
        reader->Add(*r.input, q.s, q.o, snap.Get(q.o));
        if (objects != nullptr) objects->push_back(q.o);
        return true;
      });
    }
  }
}

// Reads one object's perceptions and dimensions from `snap`, exactly as the
// whole-store read of Derived::perceptions() sees them.
ObjectState ReadObject(const store::Snapshot& snap,
                       const InputIds& ids,
                       const UnitTable& units,
                       TermId object) {
  som::PerceptionReader reader;
  std::vector<TermId> perceptions;
  for (const auto& [input, p] : ids.of_role(Role::kObjectActedOn)) {
    snap.Scan(QuadPattern{.p = p, .o = object}, [&](const Quad& q) {
      perceptions.push_back(q.s);
      return true;
    });
  }
  std::sort(perceptions.begin(), perceptions.end());
  perceptions.erase(std::unique(perceptions.begin(), perceptions.end()), perceptions.end());
  for (TermId d : perceptions) {
    // Every object the perception acts on: the reader picks one of them.
    FeedSubject(snap, ids, Role::kObjectActedOn, d, &reader);
    FeedSubject(snap, ids, Role::kStartTime, d, &reader);
    FeedSubject(snap, ids, Role::kTouch, d, &reader);
    std::vector<TermId> matrices;
    FeedSubject(snap, ids, Role::kEventOccursAt, d, &reader, &matrices);
    for (TermId m : matrices) FeedSubject(snap, ids, Role::kMatrixElement, m, &reader);
  }
  FeedSubject(snap, ids, Role::kDimension, object, &reader);
  ObjectState out;
  bool any_object_perception = false;
  for (const som::PerceptionReader::Perception& r : reader.Perceptions()) {
    if (static_cast<TermId>(r.object) != object) continue;
    out.detections.push_back(Detection{r.time, r.perception, r.pose});
    any_object_perception = any_object_perception || !r.touch;
  }
  out.touch_only = !out.detections.empty() && !any_object_perception;
  std::sort(out.detections.begin(), out.detections.end(),
            [](const Detection& a, const Detection& b) {
              return a.start < b.start || (a.start == b.start && a.perception < b.perception);
            });
  auto dims = reader.Dimensions(SiOf(units));
  if (auto it = dims.find(object); it != dims.end()) out.dims = it->second;
  return out;
}

bool SameDetection(const Detection& a, const Detection& b) {
  return a.start == b.start && a.perception == b.perception && a.pose == b.pose;
}

// Vectors equal, NaN equal to NaN (an axis not stated).
bool SameDims(const std::optional<Eigen::Vector3d>& a, const std::optional<Eigen::Vector3d>& b) {
  if (a.has_value() != b.has_value()) return false;
  if (!a) return true;
  for (int i = 0; i < 3; ++i) {
    const double x = (*a)[i], y = (*b)[i];
    if (!(x == y || (std::isnan(x) && std::isnan(y)))) return false;
  }
  return true;
}

std::optional<Eigen::Vector3d> DimsOf(const Derived::Perceptions& p, TermId object) {
  const Eigen::Vector3d* v = p.dims.Find(object);
  return v != nullptr ? std::optional<Eigen::Vector3d>(*v) : std::nullopt;
}

constexpr double kInf = std::numeric_limits<double>::infinity();

}  // namespace

const Derived::Perceptions& Derived::perceptions() const {
  std::call_once(perceptions_once_, [this] {
    if (perceptions_) return;  // made by Next()
    auto p = std::make_shared<Perceptions>();
    const store::Snapshot& snap = snap_;
    // One range scan per predicate the reader needs, not per-perception lookups.
    som::PerceptionReader reader;
    for (const Input& in : som::PerceptionReader::Inputs()) {
      auto p_id = snap.LookupIri(in.predicate);
      if (!p_id) continue;
      QuadPattern pat{.p = *p_id};
      if (!in.object.empty()) {
        auto o_id = snap.LookupIri(in.object);
        if (!o_id) continue;
        pat.o = *o_id;
      }
      snap.Scan(pat, [&](const Quad& q) {
        reader.Add(in, q.s, q.o, snap.Get(q.o));
        return true;
      });
    }
    std::unordered_set<TermId> touched, perceived_as_object;
    for (const som::PerceptionReader::Perception& r : reader.Perceptions()) {
      const TermId object = static_cast<TermId>(r.object);
      p->timeline.Add(object, Detection{r.time, r.perception, r.pose});
      (r.touch ? touched : perceived_as_object).insert(object);
    }
    p->timeline.Finish();
    std::vector<TermId> touch_only;
    for (TermId o : touched) {
      if (perceived_as_object.count(o) == 0) touch_only.push_back(o);
    }
    std::sort(touch_only.begin(), touch_only.end());
    for (TermId o : touch_only) p->touch_only.Set(o, true);
    auto dims = reader.Dimensions(SiOf(units));
    std::vector<std::pair<uint64_t, Eigen::Vector3d>> sorted(dims.begin(), dims.end());
    std::sort(sorted.begin(), sorted.end(),
              [](const auto& a, const auto& b) { return a.first < b.first; });
    for (const auto& [object, v] : sorted) p->dims.Set(object, v);
    perceptions_ = std::move(p);
    perceptions_ready_.store(perceptions_.get(), std::memory_order_release);
  });
  return *perceptions_;
}

std::shared_ptr<const Derived> Derived::Next(const Derived& prev, const store::Snapshot& snap) {
  // Every commit since prev: writers publish out of turn, so prev may lag
  // several versions behind (the union of their changes is a superset of
  // what changed between the two, which is all the steps below need).
  std::vector<const store::CommitDelta*> deltas;
  if (!snap.DeltasSince(prev.version(), &deltas) || deltas.empty()) return nullptr;
  std::vector<const std::vector<Quad>*> changed;
  for (const store::CommitDelta* d : deltas) {
    changed.push_back(&d->added);
    changed.push_back(&d->removed);
  }
  // Schema triples: the predicates Schema reads (rdf:type only with the
  // property kinds it reads as object).
  std::unordered_set<TermId> schema_preds, unit_preds, kinds;
  auto add = [&](std::unordered_set<TermId>* set, std::string_view ns, std::string_view local) {
    if (auto id = Iri(snap, ns, local)) set->insert(*id);
  };
  add(&schema_preds, kRdfs, "subClassOf");
  add(&schema_preds, kRdfs, "subPropertyOf");
  add(&schema_preds, kOwl, "inverseOf");
  add(&schema_preds, kComputable, "target");
  add(&schema_preds, kComputable, "command");
  add(&unit_preds, kQudt, "conversionMultiplier");
  add(&unit_preds, kQudt, "conversionOffset");
  add(&unit_preds, kQudt, "quantityKind");
  add(&kinds, kOwl, "TransitiveProperty");
  add(&kinds, kOwl, "SymmetricProperty");
  const auto type = snap.LookupIri(kRdfType);
  bool schema_changed = false, units_changed = false;
  for (const auto* list : changed) {
    for (const Quad& q : *list) {
      if (unit_preds.count(q.p) != 0) units_changed = true;
      if (schema_preds.count(q.p) != 0 || (type && q.p == *type && kinds.count(q.o) != 0)) {
        schema_changed = true;
      }
    }
  }
  schema_changed = schema_changed || units_changed;
  std::shared_ptr<const Schema> schema =
      schema_changed ? std::make_shared<const Schema>(snap) : prev.schema_;
  auto next = std::shared_ptr<Derived>(new Derived(snap, std::move(schema)));
  // Dimensions are read in SI: new units re-read them all (on first use).
  const Perceptions* before = prev.perceptions_ready_.load(std::memory_order_acquire);
  if (units_changed || before == nullptr) return next;

  // The objects whose perceptions or dimensions the commit may change.
  const InputIds ids(snap);
  std::unordered_set<TermId> perceptions, matrices, objects;
  for (const auto* list : changed) {
    for (const Quad& q : *list) {
      auto it = ids.by_predicate.find(q.p);
      if (it == ids.by_predicate.end()) continue;
      for (const InputIds::Resolved& r : it->second) {
        if (r.object && q.o != *r.object) continue;
        switch (r.input->role) {
          case Role::kObjectActedOn:
            perceptions.insert(q.s);
            objects.insert(q.o);
            break;
          case Role::kEventOccursAt:
          case Role::kStartTime:
          case Role::kTouch:
            perceptions.insert(q.s);
            break;
          case Role::kMatrixElement:
            matrices.insert(q.s);
            break;
          case Role::kDimension:
            objects.insert(q.s);
            break;
        }
      }
    }
  }
  // Before and after the commit: the perceptions a changed matrix places,
  // the objects a changed perception acts on.
  const std::array<const store::Snapshot*, 2> both = {&prev.snap_, &snap};
  for (const auto& [input, p] : ids.of_role(Role::kEventOccursAt)) {
    for (TermId m : matrices) {
      for (const store::Snapshot* s : both) {
        s->Scan(QuadPattern{.p = p, .o = m}, [&](const Quad& q) {
          perceptions.insert(q.s);
          return true;
        });
      }
    }
  }
  for (const auto& [input, p] : ids.of_role(Role::kObjectActedOn)) {
    for (TermId d : perceptions) {
      for (const store::Snapshot* s : both) {
        s->Scan(QuadPattern{.s = d, .p = p}, [&](const Quad& q) {
          objects.insert(q.o);
          return true;
        });
      }
    }
  }

  auto p = std::make_shared<Perceptions>(*before);  // O(1): shares every object
  std::vector<TermId> sorted(objects.begin(), objects.end());
  std::sort(sorted.begin(), sorted.end());
  std::vector<geometry::WorldState::Change> live_changes;
  double changed_from = kInf;  // worlds before this time are unchanged
  for (TermId object : sorted) {
    ObjectState now = ReadObject(snap, ids, next->units, object);
    const std::vector<Detection>& old = before->timeline.Of(object);
    const std::optional<Eigen::Vector3d> old_dims = DimsOf(*before, object);
    const bool old_touch = before->touch_only.Find(object) != nullptr;
    size_t same = 0;
    while (same < old.size() && same < now.detections.size() &&
           SameDetection(old[same], now.detections[same])) {
      ++same;
    }
    const bool detections_same = same == old.size() && same == now.detections.size();
    const bool dims_same = SameDims(old_dims, now.dims);
    if (detections_same && dims_same && old_touch == now.touch_only) continue;
    if (!dims_same || old_touch != now.touch_only) {
      changed_from = -kInf;
    } else {
      if (same < old.size()) changed_from = std::min(changed_from, old[same].start);
      if (same < now.detections.size()) {
        changed_from = std::min(changed_from, now.detections[same].start);
      }
    }
    if (now.dims) {
      p->dims.Set(object, *now.dims);
    } else {
      p->dims.Erase(object);
    }
    if (now.touch_only) {
      p->touch_only.Set(object, true);
    } else {
      p->touch_only.Erase(object);
    }
    p->timeline.SetObject(object, std::move(now.detections));
    live_changes.push_back({object, next->BoxAt(*p, object, kInf)});
  }
  next->perceptions_ = p;
  next->perceptions_ready_.store(p.get(), std::memory_order_release);
  std::call_once(next->perceptions_once_, [] {});

  // World states: the live ones get the changed objects; past ones before
  // the first changed start time are still exact.
  std::lock_guard<std::mutex> lock(prev.worlds_mu_);
  for (size_t i = 0; i < prev.live_.size(); ++i) {
    if (!prev.live_[i]) continue;
    next->live_[i] = live_changes.empty() ? prev.live_[i] : prev.live_[i]->Update(live_changes);
  }
  for (const auto& [key, world] : prev.worlds_) {
    if (key.first < changed_from) next->worlds_.emplace(key, world);
  }
  return next;
}

std::optional<OrientedBox> Derived::BoxAt(const Perceptions& p, uint64_t object, double t) const {
  if (p.touch_only.Find(object) != nullptr) return std::nullopt;
  const Detection* d = p.timeline.At(object, t);
  if (d == nullptr) return std::nullopt;
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
  bool has_size = false;
  const Eigen::Vector3d* dim = p.dims.Find(object);
  if (dim != nullptr && dim->allFinite()) {
    size = *dim;
    has_size = true;
  }
  return OrientedBox::FromRowMajor(d->pose, size, has_size);
}

std::shared_ptr<const WorldState> Derived::BuildWorld(double t, Semantics semantics) const {
  const Perceptions& p = perceptions();
  std::vector<WorldState::Entry> entries;
  entries.reserve(p.timeline.object_count());
  p.timeline.ForEachObject([&](uint64_t object, const std::vector<Detection>&) {
    if (auto box = BoxAt(p, object, t)) entries.push_back({object, *box});
  });
  return WorldState::Build(std::move(entries), semantics);
}

std::shared_ptr<const WorldState> Derived::WorldAt(double t, Semantics semantics) const {
  const Perceptions& p = perceptions();
  const size_t sem = static_cast<size_t>(semantics);
  if (t >= p.timeline.LastStart()) {
    {
      std::lock_guard<std::mutex> lock(worlds_mu_);
      if (live_[sem]) return live_[sem];
    }
    auto state = BuildWorld(kInf, semantics);
    std::lock_guard<std::mutex> lock(worlds_mu_);
    if (!live_[sem]) live_[sem] = state;
    return live_[sem];
  }
  const auto key = std::make_pair(p.timeline.CanonicalTime(t), static_cast<int>(semantics));
  {
    std::lock_guard<std::mutex> lock(worlds_mu_);
    auto it = worlds_.find(key);
    if (it != worlds_.end()) return it->second;
  }
  auto state = BuildWorld(key.first, semantics);
  std::lock_guard<std::mutex> lock(worlds_mu_);
  if (worlds_.size() >= 32) worlds_.erase(worlds_.begin());
  worlds_.emplace(key, state);
  return state;
}
}  // namespace somkb::reason::internal
