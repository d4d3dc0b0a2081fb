// SPDX-License-Identifier: BSD-3-Clause
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <deque>

#include "reason/kb_internal.h"

namespace somkb::reason::internal {
using geometry::OrientedBox;
using geometry::Semantics;
using geometry::WorldState;

namespace {

using store::Quad;
using store::QuadPattern;

constexpr std::string_view kRdfs = "http://www.w3.org/2000/01/rdf-schema#";
constexpr std::string_view kOwl = "http://www.w3.org/2002/07/owl#";
constexpr std::string_view kRdfType = "http://www.w3.org/1999/02/22-rdf-syntax-ns#type";
constexpr std::string_view kQudt = "http://qudt.org/schema/qudt#";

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

std::optional<double> TimeFromIri(std::string_view iri) {
  const size_t pos = iri.rfind("timepoint_");
  if (pos == std::string_view::npos) return std::nullopt;
  std::string_view digits = iri.substr(pos + 10);
  double value = 0;
  auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
  if (ec != std::errc() || end != digits.data() + digits.size()) return std::nullopt;
  return value;
}

std::string FormatSeconds(double seconds) {
  char buf[64];
  if (std::floor(seconds) == seconds && std::abs(seconds) < 1e15) {
    std::snprintf(buf, sizeof buf, "%.0f", seconds);
  } else {
    std::snprintf(buf, sizeof buf, "%.17g", seconds);
    // Shortest form that round-trips.
    for (int prec = 1; prec <= 17; ++prec) {
      char tmp[64];
      std::snprintf(tmp, sizeof tmp, "%.*g", prec, seconds);
      if (std::strtod(tmp, nullptr) == seconds) {
        std::snprintf(buf, sizeof buf, "%s", tmp);
        break;
      }
    }
  }
  return buf;
}

const Derived::Perceptions& Derived::perceptions() const {
  std::call_once(perceptions_once_, [this] {
    auto p = std::make_unique<Perceptions>();
    const store::Snapshot& snap = snap_;
    // Bulk scans by predicate (one range scan each) instead of per-perception lookups.
    std::unordered_map<TermId, TermId> object_of, matrix_of;
    std::unordered_map<TermId, double> start_of;
    ForEach(snap, kKnowrob, "objectActedOn", [&](TermId d, TermId o) { object_of[d] = o; });
    ForEach(snap, kKnowrob, "eventOccursAt", [&](TermId d, TermId m) { matrix_of[d] = m; });
    ForEach(snap, kKnowrob, "startTime", [&](TermId d, TermId t) {
      store::TermView v = snap.Get(t);
      std::optional<double> secs = v.is_literal() ? v.AsDouble() : TimeFromIri(v.value);
      if (secs) start_of[d] = *secs;
    });
    std::unordered_map<TermId, std::array<double, 16>> matrices;
    for (int r = 0; r < 4; ++r) {
      for (int c = 0; c < 4; ++c) {
        const std::string local = "m" + std::to_string(r) + std::to_string(c);
        ForEach(snap, kKnowrob, local, [&](TermId m, TermId v) {
          auto value = snap.Get(v).AsDouble();
          if (!value) return;
          auto [it, inserted] = matrices.try_emplace(m);
          if (inserted) {
            it->second.fill(0.0);
            it->second[0] = it->second[5] = it->second[10] = it->second[15] = 1.0;
          }
          it->second[static_cast<size_t>(4 * r + c)] = *value;
        });
      }
    }
    for (const auto& [d, object] : object_of) {
      auto m = matrix_of.find(d);
      auto t = start_of.find(d);
      if (m == matrix_of.end() || t == start_of.end()) continue;
      auto mat = matrices.find(m->second);
      if (mat == matrices.end()) continue;
      Detection det;
      det.start = t->second;
      det.perception = d;
      det.pose = mat->second;
      p->timeline.Add(object, det);
    }
    p->timeline.Finish();
    // Dimensions in metres (unit-typed literals converted, plain numbers SI).
    auto read_dim = [&](std::string_view local, int axis) {
      ForEach(snap, kKnowrob, local, [&](TermId obj, TermId lit) {
        store::TermView v = snap.Get(lit);
        auto value = v.AsDouble();
        if (!value && v.is_literal()) {
          // Unit-typed literals: AsDouble may not know the datatype.
          double x = 0;
          auto [end, ec] = std::from_chars(v.value.data(), v.value.data() + v.value.size(), x);
          if (ec == std::errc() && end == v.value.data() + v.value.size()) value = x;
        }
        if (!value) return;
        double si = *value;
        if (v.is_literal() && units.Find(v.datatype) != nullptr) {
          si = units.ToSi(*value, v.datatype).value_or(*value);
        }
        auto [it, inserted] = p->dims.try_emplace(obj, Eigen::Vector3d::Constant(std::nan("")));
        it->second[axis] = si;
      });
    };
    read_dim("depthOfObject", 0);
    read_dim("widthOfObject", 1);
    read_dim("heightOfObject", 2);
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
