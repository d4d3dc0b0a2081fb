// SPDX-License-Identifier: BSD-3-Clause
//
// Object scoring against the simulator's truth (see evaluate_objects.h).
#include "somkb/mapping/evaluate_objects.h"

#include <algorithm>
#include <cmath>

#include "mapping/truth.h"

namespace somkb::mapping {
namespace {

struct TruthItem {
  std::string klass;
  Eigen::Vector3d centre;
  double height = 0;
  bool taken = false;
};

}  // namespace

Result<ObjectScore> EvaluateObjects(const SemanticMap& map,
                                    const std::string& truth_path,
                                    const Eigen::Isometry3d& T,
                                    double max_distance) {
  SOMKB_ASSIGN_OR_RETURN(const truth::SimTruth doc, truth::ReadSimTruth(truth_path));
  std::vector<TruthItem> items;
  for (const truth::Object& o : doc.objects) {
    if (o.klass != "Cup" && o.klass != "Bottle" && o.klass != "DinnerPlate") continue;
    // Items inside cupboards are out of sight; those on counters and tables are the truth.
    if (o.parent_class != "CounterTop" && o.parent_class != "KitchenTable") continue;
    TruthItem t;
    t.klass = o.klass;
    t.centre = o.pose.translation();
    t.height = o.dimensions.z();
    items.push_back(t);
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
