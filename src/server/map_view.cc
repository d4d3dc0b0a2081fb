// SPDX-License-Identifier: BSD-3-Clause
#include "somkb/server/map_view.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <set>
#include <utility>

#include "somkb/som/vocabulary.h"

namespace somkb::server {
namespace {

using nlohmann::json;

// Every solution of `query`, each as {"Var": value}. Read-only: a view never
// changes the KB, whatever the server allows its clients.
Result<std::vector<json>> AskAll(Backend& backend,
                                 const std::string& query,
                                 std::optional<double> time,
                                 const MapViewLimits& limits) {
  AskSpec spec;
  spec.query = query;
  spec.deadline = std::chrono::steady_clock::now() + limits.timeout;
  spec.time = time;
  spec.max_inferences = limits.max_inferences;
  spec.max_memory_bytes = limits.max_memory_bytes;
  spec.read_only = true;
  SOMKB_ASSIGN_OR_RETURN(std::unique_ptr<AskCursor> cursor, backend.Ask(spec));
  std::vector<json> out;
  Bindings b;
  for (;;) {
    b.clear();
    SOMKB_ASSIGN_OR_RETURN(bool more, cursor->Next(&b));
    if (!more) break;
    json row = json::object();
    for (auto& [name, value] : b) row[name] = std::move(value);
    out.push_back(std::move(row));
  }
  return out;
}

// A number from a solution value (numbers, or the strings "inf"/"nan" the
// protocol writes for non-finite floats, which the page cannot use).
std::optional<double> Number(const json& v) {
  if (v.is_number()) {
    double d = v.get<double>();
    if (std::isfinite(d)) return d;
  }
  return std::nullopt;
}

json NumberOrNull(const json& list) {
  if (list.is_array() && !list.empty())
    if (auto d = Number(list[0])) return *d;
  return nullptr;
}

// [x, y, z] from a list of such triples (the first), or null.
json Vec3OrNull(const json& list) {
  if (!list.is_array() || list.empty() || !list[0].is_array() || list[0].size() != 3)
    return nullptr;
  json v = json::array();
  for (const auto& c : list[0]) {
    auto d = Number(c);
    if (!d) return nullptr;
    v.push_back(*d);
  }
  return v;
}

std::string FirstString(const json& list) {
  if (list.is_array() && !list.empty() && list[0].is_string()) return list[0].get<std::string>();
  return {};
}

const std::string kObjectsQuery =
    "findall(O, (rdf_has(O, knowrob:describedInMap, _) ; rdf_has(_P, knowrob:objectActedOn, O)), "
    "Os0), sort(Os0, Os), member(O, Os), "
    "findall(C, map_object_type(O, C), Cs), "
    "findall(L, map_object_label(O, L), Ls), "
    "findall([D, W, H], object_extents(O, D, W, H), Dims), "
    "somkb_now(T), findall(Pose, object_pose_at_time(O, T, Pose), Poses), "
    "map_direct_parts(O, Parts), "
    "findall(Tr, opening_trajectory(O, Tr), Trs)";

// Joints as objects.pl and the articulation writer state them (knowrob's
// connectedTo-Rigidly both bodies, somkb:jointParent/jointChild when learnt,
// hingedTo/prismaticallyConnectedTo from the child to the parent).
const std::string kJointsQuery =
    "( rdfs_individual_of(J, knowrob:'HingedJoint'), Type = hinged "
    "; rdfs_individual_of(J, knowrob:'PrismaticJoint'), Type = prismatic ), "
    "findall(X, rdf_has(J, knowrob:'connectedTo-Rigidly', X), Conn), "
    "findall(X, rdf_has(J, '" +
    std::string(som::vocab::kSomkbJointParent) +
    "', X), Par), "
    "findall(X, rdf_has(J, '" +
    std::string(som::vocab::kSomkbJointChild) +
    "', X), Chi), "
    "findall([A, B], ((rdf_has(A, knowrob:hingedTo, B) ; "
    "rdf_has(A, knowrob:prismaticallyConnectedTo, B)), memberchk(A, Conn)), Att), "
    "findall([X, Y, Z], (rdf_has(J, knowrob:direction, V), rdf_has_value(V, knowrob:vectorX, X), "
    "rdf_has_value(V, knowrob:vectorY, Y), rdf_has_value(V, knowrob:vectorZ, Z)), Dir), "
    "findall([X, Y, Z], (rdf_has(J, knowrob:origin, V), rdf_has_value(V, knowrob:xCoord, X), "
    "rdf_has_value(V, knowrob:yCoord, Y), rdf_has_value(V, knowrob:zCoord, Z)), Org), "
    "findall(V, rdf_has_value(J, knowrob:minJointValue, V), Min), "
    "findall(V, rdf_has_value(J, knowrob:maxJointValue, V), Max), "
    "findall(V, rdf_has_value(J, knowrob:turnRadius, V), Rad), "
    "somkb_now(T), findall(P, object_pose_at_time(J, T, P), JPose)";

}  // namespace

Result<json> MapObjects(Backend& backend, std::optional<double> time, const MapViewLimits& limits) {
  SOMKB_ASSIGN_OR_RETURN(auto rows, AskAll(backend, kObjectsQuery, time, limits));
  SOMKB_ASSIGN_OR_RETURN(auto joints, AskAll(backend, kJointsQuery, time, limits));

  // The moving part of each joint: jointChild when stated, else the body
  // hinged/prismatically connected to another, else the second body.
  std::map<std::string, json> joint_of;
  for (const auto& j : joints) {
    const std::string iri = j["J"].is_string() ? j["J"].get<std::string>() : "";
    if (iri.empty()) continue;
    std::string child = FirstString(j["Chi"]), parent = FirstString(j["Par"]);
    if (child.empty()) {
      for (const auto& ab : j["Att"]) {
        if (ab.is_array() && ab.size() == 2 && ab[0].is_string() && ab[1].is_string()) {
          child = ab[0].get<std::string>();
          if (parent.empty()) parent = ab[1].get<std::string>();
          break;
        }
      }
    }
    const json& conn = j["Conn"];
    if (child.empty() && conn.is_array() && conn.size() == 2 && conn[1].is_string())
      child = conn[1].get<std::string>();
    if (parent.empty() && conn.is_array()) {
      for (const auto& c : conn)
        if (c.is_string() && c.get<std::string>() != child) parent = c.get<std::string>();
    }
    if (child.empty()) continue;
    json origin = Vec3OrNull(j["Org"]);
    // Without a stated origin a hinge's axis passes through the joint's own
    // perceived position (how KnowRob's maps place it).
    if (origin.is_null() && j["JPose"].is_array() && !j["JPose"].empty() &&
        j["JPose"][0].is_array() && j["JPose"][0].size() == 16) {
      const json& m = j["JPose"][0];
      auto x = Number(m[3]), y = Number(m[7]), z = Number(m[11]);
      if (x && y && z) origin = json::array({*x, *y, *z});
    }
    joint_of[child] = json{{"iri", iri},
                           {"type", j["Type"]},
                           {"parent", parent.empty() ? json(nullptr) : json(parent)},
                           {"axis", Vec3OrNull(j["Dir"])},
                           {"origin", origin},
                           {"min", NumberOrNull(j["Min"])},
                           {"max", NumberOrNull(j["Max"])},
                           {"radius", NumberOrNull(j["Rad"])}};
  }

  json out = json::array();
  for (auto& r : rows) {
    if (!r["O"].is_string()) continue;  // a blank or literal object of a perception
    const std::string iri = r["O"].get<std::string>();
    json obj{{"iri", iri}};
    std::string cls = FirstString(r["Cs"]);
    obj["class"] = cls.empty() ? json(nullptr) : json(cls);
    std::string label = FirstString(r["Ls"]);
    obj["label"] = label.empty() ? json(std::string(som::vocab::LocalName(iri))) : json(label);
    json box = nullptr;
    if (r["Dims"].is_array() && !r["Dims"].empty() && r["Dims"][0].is_array()) {
      const json& d = r["Dims"][0];
      auto x = Number(d[0]), y = Number(d[1]), z = Number(d[2]);
      if (x && y && z && *x > 0 && *y > 0 && *z > 0) box = json{{"size", {*x, *y, *z}}};
    }
    obj["box"] = std::move(box);
    json pose = nullptr;
    if (r["Poses"].is_array() && !r["Poses"].empty() && r["Poses"][0].is_array() &&
        r["Poses"][0].size() == 16) {
      pose = json::array();
      for (const auto& e : r["Poses"][0]) {
        auto d = Number(e);
        if (!d) {
          pose = nullptr;
          break;
        }
        pose.push_back(*d);
      }
    }
    obj["pose"] = std::move(pose);
    obj["parts"] = r["Parts"].is_array() ? r["Parts"] : json::array();
    auto jt = joint_of.find(iri);
    obj["joint"] = jt == joint_of.end() ? json(nullptr) : jt->second;
    json traj = json::array();
    if (r["Trs"].is_array() && !r["Trs"].empty() && r["Trs"][0].is_array()) {
      for (const auto& p : r["Trs"][0]) {
        json v = Vec3OrNull(json::array({p}));
        if (!v.is_null()) traj.push_back(std::move(v));
      }
    }
    obj["trajectory"] = std::move(traj);
    out.push_back(std::move(obj));
  }
  return out;
}

Result<json> MapSummary(Backend& backend,
                        const MapViewLimits& limits,
                        std::vector<MapFile>* files) {
  const std::string maps_query =
      "rdfs_individual_of(M, knowrob:'SemanticEnvironmentMap'), "
      "findall(L, map_object_label(M, L), Ls), "
      "findall(F, (rdf_has(M, knowrob:pathToCadModel, F0), strip_literal_type(F0, F)), Cad), "
      "findall(F, (rdf_has(M, knowrob:linkToMapFile, F0), strip_literal_type(F0, F)), Link)";
  SOMKB_ASSIGN_OR_RETURN(auto maps, AskAll(backend, maps_query, std::nullopt, limits));
  json out{{"maps", json::array()}, {"files", json::array()}, {"times", json::array()}};
  std::set<std::string> seen;
  for (auto& m : maps) {
    if (!m["M"].is_string()) continue;
    const std::string iri = m["M"].get<std::string>();
    if (!seen.insert(iri).second) continue;
    std::string label = FirstString(m["Ls"]);
    out["maps"].push_back({{"iri", iri}, {"label", label.empty() ? iri : label}});
    // A mesh when the KB has one (the page shows the textured surface), else
    // the merged cloud; other formats (.pcd) the page cannot draw.
    auto add = [&](const json& list, bool mesh) {
      bool any = false;
      for (const auto& f : list) {
        if (!f.is_string()) continue;
        std::string path = f.get<std::string>();
        std::string ext = std::filesystem::path(path).extension().string();
        std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
        bool ok = mesh ? (ext == ".glb" || ext == ".gltf" || ext == ".ply") : ext == ".ply";
        if (!ok) continue;
        files->push_back(MapFile{iri, mesh ? "mesh" : "cloud", path});
        out["files"].push_back({{"map", iri},
                                {"kind", mesh ? "mesh" : "cloud"},
                                {"url", "/map/files/" + std::to_string(files->size() - 1)},
                                {"name", std::filesystem::path(path).filename().string()}});
        any = true;
      }
      return any;
    };
    if (!add(m["Cad"], true)) add(m["Link"], false);
  }
  const std::string times_query =
      "findall(T, (rdf_has(P, knowrob:objectActedOn, _), rdf_has(P, knowrob:startTime, T)), Ts)";
  SOMKB_ASSIGN_OR_RETURN(auto times, AskAll(backend, times_query, std::nullopt, limits));
  std::set<double> ts;
  if (!times.empty() && times[0]["Ts"].is_array()) {
    for (const auto& t : times[0]["Ts"]) {
      if (t.is_string()) {
        if (auto s = som::vocab::SecondsOfTimePoint(t.get<std::string>())) ts.insert(*s);
      } else if (t.is_object() && t.contains("literal") && t["literal"].is_string()) {
        char* end = nullptr;
        const std::string& text = t["literal"].get_ref<const std::string&>();
        double d = std::strtod(text.c_str(), &end);
        if (end != text.c_str() && std::isfinite(d)) ts.insert(d);
      } else if (auto d = Number(t)) {
        ts.insert(*d);
      }
    }
  }
  for (double t : ts) out["times"].push_back(t);

  // Where the capture's camera stood and looked (its optical z axis): the
  // page frames the map from there, the room's open side that the fronts face.
  const std::string views_query =
      "rdfs_individual_of(C, knowrob:'Camera'), "
      "findall([X, Y, Z, FX, FY, FZ], (rdf_has(P, knowrob:objectActedOn, C), "
      "rdf_has(P, knowrob:eventOccursAt, M), "
      "rdf_has_value(M, knowrob:m03, X), rdf_has_value(M, knowrob:m13, Y), "
      "rdf_has_value(M, knowrob:m23, Z), rdf_has_value(M, knowrob:m02, FX), "
      "rdf_has_value(M, knowrob:m12, FY), rdf_has_value(M, knowrob:m22, FZ)), Vs)";
  SOMKB_ASSIGN_OR_RETURN(auto cams, AskAll(backend, views_query, std::nullopt, limits));
  std::vector<json> views;
  for (auto& c : cams) {
    if (!c["Vs"].is_array()) continue;
    for (const auto& v : c["Vs"]) {
      if (!v.is_array() || v.size() != 6) continue;
      json view = json::array();
      for (const auto& e : v)
        if (auto d = Number(e)) view.push_back(*d);
      if (view.size() == 6)
        views.push_back(
            {{"position", {view[0], view[1], view[2]}}, {"forward", {view[3], view[4], view[5]}}});
    }
  }
  // A long capture has thousands: an even subset says the same to the page.
  constexpr size_t kMaxViews = 200;
  const size_t step = (views.size() + kMaxViews - 1) / kMaxViews;
  out["views"] = json::array();
  for (size_t i = 0; i < views.size(); i += std::max<size_t>(step, 1))
    out["views"].push_back(std::move(views[i]));
  return out;
}

}  // namespace somkb::server
