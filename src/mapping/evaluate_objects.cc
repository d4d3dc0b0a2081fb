// SPDX-License-Identifier: BSD-3-Clause
//
// Object scoring against the simulator's truth (see evaluate_objects.h).
#include "somkb/mapping/evaluate_objects.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

namespace somkb::mapping {
namespace {

struct TruthItem {
  std::string klass;
  Eigen::Vector3d centre;
  double height = 0;
  bool taken = false;
};

Eigen::Vector3d Vec3(const nlohmann::json& j) {
  return {j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>()};
}

}  // namespace

Result<ObjectScore> EvaluateObjects(const SemanticMap& map,
                                    const std::string& truth_path,
                                    const Eigen::Isometry3d& T,
                                    double max_distance) {
  std::ifstream in(truth_path);
  if (!in) return IOError(truth_path + ": cannot read the truth; pass CAPTURE/truth.json");
  std::vector<TruthItem> items;
  try {
    const nlohmann::json j = nlohmann::json::parse(in);
    std::map<std::string, std::string> klass;
    for (const auto& o : j.at("objects")) klass[o.at("id")] = o.at("class");
    for (const auto& o : j.at("objects")) {
      const std::string c = o.at("class");
      if (c != "Cup" && c != "Bottle" && c != "DinnerPlate") continue;
      if (!o.value("parent", nlohmann::json()).is_string()) continue;
      const std::string parent = klass[o.at("parent").get<std::string>()];
      // Items inside cupboards are out of sight; those on counters and tables are the truth.
      if (parent != "CounterTop" && parent != "KitchenTable") continue;
      TruthItem t;
      t.klass = c;
      t.centre = Vec3(o.at("pose").at("position"));
      t.height = Vec3(o.at("dimensions")).z();
      items.push_back(t);
    }
  } catch (const std::exception& e) {
    return CorruptionError(truth_path + ": not a simulator truth.json (" + e.what() + ")");
  }
  ObjectScore s;
  s.truth = static_cast<int>(items.size());
  s.built = static_cast<int>(map.objects.size());
  for (const TruthItem& t : items) ++s.classes[t.klass].truth;
  // Closest pairs first, so that a near object is not taken by a farther one.
  struct Pair {
    double dist;
    std::size_t built, truth;
  };
  std::vector<Pair> pairs;
  std::vector<Eigen::Vector3d> centres;
  for (std::size_t b = 0; b < map.objects.size(); ++b) {
    const SurfaceObject& o = map.objects[b];
    ++s.classes[SurfaceObjectClassName(o.klass)].built;
    centres.push_back(T * o.T_world_box.translation());
    for (std::size_t t = 0; t < items.size(); ++t) {
      const Eigen::Vector3d d = centres.back() - items[t].centre;
      const double foot = std::hypot(d.x(), d.y());
      if (foot <= max_distance) pairs.push_back({foot, b, t});
    }
  }
  std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) {
    return a.dist < b.dist ||
           (a.dist == b.dist && (a.built < b.built || (a.built == b.built && a.truth < b.truth)));
  });
  std::vector<bool> built_taken(map.objects.size(), false);
  for (const Pair& p : pairs) {
    if (built_taken[p.built] || items[p.truth].taken) continue;
    built_taken[p.built] = items[p.truth].taken = true;
    const TruthItem& t = items[p.truth];
    const SurfaceObject& o = map.objects[p.built];
    ++s.matched;
    ++s.classes[t.klass].found;
    if (SurfaceObjectClassName(o.klass) == t.klass) {
      ++s.right;
      ++s.classes[t.klass].right;
    }
    s.position_errors.push_back((centres[p.built] - t.centre).norm());
    s.height_errors.push_back(std::abs(o.size.z() - t.height));
  }
  return s;
}

}  // namespace somkb::mapping
