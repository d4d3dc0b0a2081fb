// SPDX-License-Identifier: BSD-3-Clause
//
// The simulator's truth.json reader (see truth.h).
#include "mapping/truth.h"

#include <fstream>
#include <map>
#include <nlohmann/json.hpp>

namespace somkb::mapping::truth {
namespace {

using nlohmann::json;

// A bad field: named by its path in the document so that the user can look.
struct FieldError {
  std::string field, problem;
};

const json& Member(const json& j, const std::string& key, const std::string& where) {
  if (!j.is_object() || !j.contains(key))
    throw FieldError{where.empty() ? key : where + "." + key, "is missing"};
  return j.at(key);
}

std::string Text(const json& j, const std::string& where) {
  if (!j.is_string()) throw FieldError{where, "must be a string"};
  return j.get<std::string>();
}

// A string, or null (no parent).
std::string OptionalText(const json& j, const std::string& key, const std::string& where) {
  if (!j.contains(key) || j.at(key).is_null()) return {};
  return Text(j.at(key), where + "." + key);
}

Eigen::VectorXd Numbers(const json& j, int n, const std::string& where) {
  if (!j.is_array() || static_cast<int>(j.size()) != n)
    throw FieldError{where, "must be an array of " + std::to_string(n) + " numbers"};
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) {
    if (!j[i].is_number()) throw FieldError{where, "must be an array of numbers"};
    v[i] = j[i].get<double>();
  }
  if (!v.allFinite()) throw FieldError{where, "must be finite"};
  return v;
}

Eigen::Isometry3d Pose(const json& j, const std::string& where) {
  const Eigen::Vector3d p = Numbers(Member(j, "position", where), 3, where + ".position");
  const Eigen::VectorXd q = Numbers(Member(j, "orientation", where), 4, where + ".orientation");
  if (q.norm() < 1e-9) throw FieldError{where + ".orientation", "is not a rotation (zero norm)"};
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  // The simulator writes quaternions x y z w.
  T.linear() = Eigen::Quaterniond(q[3], q[0], q[1], q[2]).normalized().toRotationMatrix();
  T.translation() = p;
  return T;
}

}  // namespace

Result<SimTruth> ReadSimTruth(const std::string& path) {
  std::ifstream in(path);
  if (!in)
    return IOError(path +
                   ": cannot read the truth; pass CAPTURE/truth.json of a simulated capture");
  json j;
  try {
    j = json::parse(in);
  } catch (const std::exception& e) {
    return CorruptionError(path + ": not JSON (" + e.what() +
                           "); regenerate the capture with `somkb simulate`");
  }
  SimTruth t;
  try {
    const json& objects = Member(j, "objects", "");
    if (!objects.is_array()) throw FieldError{"objects", "must be an array"};
    for (std::size_t i = 0; i < objects.size(); ++i) {
      const std::string where = "objects[" + std::to_string(i) + "]";
      const json& o = objects[i];
      Object x;
      x.id = Text(Member(o, "id", where), where + ".id");
      x.klass = Text(Member(o, "class", where), where + ".class");
      x.parent = OptionalText(o, "parent", where);
      x.pose = Pose(Member(o, "pose", where), where + ".pose");
      x.dimensions = Numbers(Member(o, "dimensions", where), 3, where + ".dimensions");
      t.objects.push_back(std::move(x));
    }
    std::map<std::string, std::string> klass;
    for (const Object& o : t.objects) klass[o.id] = o.klass;
    for (std::size_t i = 0; i < t.objects.size(); ++i) {
      Object& o = t.objects[i];
      if (o.parent.empty()) continue;
      auto it = klass.find(o.parent);
      if (it == klass.end())
        throw FieldError{"objects[" + std::to_string(i) + "].parent",
                         "names '" + o.parent + "', which is no object's id"};
      o.parent_class = it->second;
    }
    const json& handles = Member(j, "handles", "");
    if (!handles.is_array()) throw FieldError{"handles", "must be an array"};
    for (std::size_t i = 0; i < handles.size(); ++i) {
      const std::string where = "handles[" + std::to_string(i) + "]";
      const json& h = handles[i];
      Handle x;
      x.id = OptionalText(h, "id", where);
      x.position = Pose(Member(h, "pose", where), where + ".pose").translation();
      if (h.contains("specular")) {
        if (!h.at("specular").is_boolean())
          throw FieldError{where + ".specular", "must be true or false"};
        x.specular = h.at("specular").get<bool>();
      }
      t.handles.push_back(x);
    }
  } catch (const FieldError& e) {
    return CorruptionError(path + ": field " + e.field + " " + e.problem +
                           "; this is not a simulator truth.json (format somkb-sim-truth/1): "
                           "regenerate the capture with `somkb simulate`");
  }
  return t;
}

}  // namespace somkb::mapping::truth
