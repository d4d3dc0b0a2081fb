// SPDX-License-Identifier: BSD-3-Clause
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <deque>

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

Derived::Derived(const store::Snapshot& snap) : snap_(snap), version_(snap.version()) {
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

const Derived::Perceptions& Derived::perceptions() const {
  std::call_once(perceptions_once_, [this] {
    auto p = std::make_unique<Perceptions>();
    const store::Snapshot& snap = snap_;
    // One range scan per predicate the reader needs, not per-perception lookups.
    som::PerceptionReader reader;
    for (const som::PerceptionReader::Input& in : som::PerceptionReader::Inputs()) {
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
    std::unordered_set<TermId> perceived_as_object;
    for (const som::PerceptionReader::Perception& r : reader.Perceptions()) {
      const TermId object = static_cast<TermId>(r.object);
      p->timeline.Add(object, Detection{r.time, r.perception, r.pose});
      if (r.touch) {
        p->touch_only.insert(object);
      } else {
        perceived_as_object.insert(object);
      }
    }
    for (TermId o : perceived_as_object) p->touch_only.erase(o);
    p->timeline.Finish();
    // Dimensions in metres (unit-typed literals converted, plain numbers SI).
    auto dims = reader.Dimensions([&](double value, std::string_view datatype) {
      if (datatype.empty() || units.Find(datatype) == nullptr) return std::optional<double>();
      Result<double> si = units.ToSi(value, datatype);
      return si.ok() ? std::optional<double>(*si) : std::nullopt;
    });
    for (auto& [object, v] : dims) p->dims.emplace(static_cast<TermId>(object), v);
    perceptions_ = std::move(p);
  });
  return *perceptions_;
}

std::shared_ptr<const WorldState> Derived::WorldAt(double t, Semantics semantics) const {
  const auto key = std::make_pair(t, static_cast<int>(semantics));
  {
    std::lock_guard<std::mutex> lock(worlds_mu_);
    auto it = worlds_.find(key);
    if (it != worlds_.end()) return it->second;
  }
  const Perceptions& p = perceptions();
  std::vector<WorldState::Entry> entries;
  entries.reserve(p.timeline.objects().size());
  for (uint64_t object : p.timeline.objects()) {
    if (p.touch_only.count(static_cast<TermId>(object)) != 0) continue;
    const Detection* d = p.timeline.At(object, t);
    if (d == nullptr) continue;
    Eigen::Vector3d size = Eigen::Vector3d::Zero();
    bool has_size = false;
    auto dim = p.dims.find(static_cast<TermId>(object));
    if (dim != p.dims.end() && dim->second.allFinite()) {
      size = dim->second;
      has_size = true;
    }
    entries.push_back({object, OrientedBox::FromRowMajor(d->pose, size, has_size)});
  }
  auto state = WorldState::Build(std::move(entries), semantics);
  std::lock_guard<std::mutex> lock(worlds_mu_);
  if (worlds_.size() >= 32) worlds_.erase(worlds_.begin());
  worlds_.emplace(key, state);
  return state;
}

}  // namespace somkb::reason::internal
