// SPDX-License-Identifier: BSD-3-Clause
//
// The interpretation's evaluator (see evaluate.h).
#include "somkb/mapping/evaluate.h"

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <set>

#include "mapping/truth.h"

namespace somkb::mapping {
namespace {

struct TruthFront {
  Eigen::Vector3d centre;  // of the outer face
  Eigen::Vector3d x_axis, y_axis;
  double width = 0, height = 0;
  FrontClass klass = FrontClass::kDoor;
};

struct TruthHandle {
  Eigen::Vector3d position;
  bool specular = false;
};

int ClassIndex(FrontClass c) { return static_cast<int>(c); }

}  // namespace

double MedianOf(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

double MaxOf(const std::vector<double>& v) {
  return v.empty() ? 0 : *std::max_element(v.begin(), v.end());
}

Result<Eigen::Isometry3d> AlignTrajectory(const std::vector<Eigen::Isometry3d>& estimate,
                                          const std::vector<Eigen::Isometry3d>& truth) {
  if (estimate.size() != truth.size() || estimate.size() < 3) {
    return InvalidArgumentError("evaluate: need >= 3 poses, as many estimated as true (got " +
                                std::to_string(estimate.size()) + " and " +
                                std::to_string(truth.size()) + ")");
  }
  // Rotations and positions both: a robot's head sweep turns the camera
  // about a nearly fixed point, which positions alone do not orient.
  Eigen::Matrix3d sum = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < estimate.size(); ++i)
    sum += truth[i].linear() * estimate[i].linear().transpose();
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(sum, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d R = svd.matrixU() * svd.matrixV().transpose();
  if (R.determinant() < 0) {
    Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
    d(2, 2) = -1;
    R = svd.matrixU() * d * svd.matrixV().transpose();
  }
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < estimate.size(); ++i)
    t += truth[i].translation() - R * estimate[i].translation();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  T.translation() = t / static_cast<double>(estimate.size());
  return T;
}

Result<InterpretScore> EvaluateInterpretation(const SemanticMap& map,
                                              const std::string& truth_path,
                                              const Eigen::Isometry3d& T) {
  SOMKB_ASSIGN_OR_RETURN(const truth::SimTruth doc, truth::ReadSimTruth(truth_path));
  std::vector<TruthFront> fronts;
  std::vector<TruthHandle> handles;
  std::vector<const truth::Object*> cabinets;
  std::set<std::string> front_parents;
  for (const truth::Object& o : doc.objects) {
    if (o.klass != "Door" && o.klass != "Drawer") continue;
    TruthFront f;
    const Eigen::Matrix3d rot = o.pose.linear();
    // The simulator's fronts face +y of their box.
    f.centre = o.pose.translation() + rot * Eigen::Vector3d(0, 0.5 * o.dimensions.y(), 0);
    f.x_axis = rot * Eigen::Vector3d::UnitX();
    f.y_axis = rot * Eigen::Vector3d::UnitZ();
    f.width = o.dimensions.x();
    f.height = o.dimensions.z();
    const std::string& parent = o.parent_class;
    f.klass = o.klass == "Drawer" ? FrontClass::kDrawer
              : (parent == "Oven" || parent == "Dishwasher" || parent == "Refrigerator")
                  ? FrontClass::kAppliance
                  : FrontClass::kDoor;
    fronts.push_back(f);
    if (!o.parent.empty()) front_parents.insert(o.parent);
  }
  // Cabinets: the bodies that hold fronts (cupboards and appliances).
  for (const truth::Object& o : doc.objects)
    if (front_parents.count(o.id)) cabinets.push_back(&o);
  for (const truth::Handle& h : doc.handles) handles.push_back({h.position, h.specular});
  InterpretScore s;
  s.truth_fronts = static_cast<int>(fronts.size());
  s.built_fronts = static_cast<int>(map.fronts.size());
  s.truth_handles = static_cast<int>(handles.size());
  s.built_handles = static_cast<int>(map.handles.size());
  s.cabinets = static_cast<int>(map.cabinets.size());
  s.truth_cabinets = static_cast<int>(cabinets.size());
  for (const auto& h : handles) s.truth_specular += h.specular;
  for (const auto& h : map.handles) s.built_specular += h.specular;

  // Fronts: greedy by centre distance; a match has its centre within a
  // quarter of the smaller truth side and rectangle overlap (IoU) >= 0.5.
  std::vector<bool> taken(fronts.size(), false);
  for (const Front& f : map.fronts) {
    const Eigen::Vector3d c = T * f.T_world_front.translation();
    int best = -1;
    double best_d = 1e9;
    for (std::size_t t = 0; t < fronts.size(); ++t) {
      if (taken[t]) continue;
      const TruthFront& tf = fronts[t];
      const Eigen::Vector3d dlt = c - tf.centre;
      if (dlt.norm() > 0.25 * std::min(tf.width, tf.height)) continue;
      const double dx = dlt.dot(tf.x_axis), dy = dlt.dot(tf.y_axis);
      const double ix = std::max(0.0, std::min(dx + 0.5 * f.width, 0.5 * tf.width) -
                                          std::max(dx - 0.5 * f.width, -0.5 * tf.width));
      const double iy = std::max(0.0, std::min(dy + 0.5 * f.height, 0.5 * tf.height) -
                                          std::max(dy - 0.5 * f.height, -0.5 * tf.height));
      const double inter = ix * iy;
      const double iou = inter / (f.width * f.height + tf.width * tf.height - inter);
      if (iou < 0.5) continue;
      if (dlt.norm() < best_d) {
        best_d = dlt.norm();
        best = static_cast<int>(t);
      }
    }
    if (best < 0) continue;
    taken[best] = true;
    ++s.matched_fronts;
    s.front_position_errors.push_back(best_d);
    s.front_size_errors.push_back(std::abs(f.width - fronts[best].width));
    s.front_size_errors.push_back(std::abs(f.height - fronts[best].height));
    s.class_right += f.klass == fronts[best].klass;
    ++s.confusion[ClassIndex(fronts[best].klass)][ClassIndex(f.klass)];
  }
  // Handles: nearest free truth handle within 5 cm.
  std::vector<bool> htaken(handles.size(), false);
  for (const Handle3d& h : map.handles) {
    const Eigen::Vector3d p = T * h.position;
    int best = -1;
    double best_d = 0.05;
    for (std::size_t t = 0; t < handles.size(); ++t) {
      const double d = (p - handles[t].position).norm();
      if (!htaken[t] && d < best_d) {
        best_d = d;
        best = static_cast<int>(t);
      }
    }
    if (best < 0) {
      s.false_specular += h.specular;
      continue;
    }
    htaken[best] = true;
    ++s.matched_handles;
    s.matched_specular += handles[best].specular;
    s.handle_position_errors.push_back(best_d);
  }
  // Cabinets: a built box matches the truth body that holds its centre
  // (nearest centre first); its width, height and depth are compared with
  // the truth box's extent along the built box's own axes, so that a body
  // turned in the map is not scored by the wrong sides.
  struct Pair {
    double dist;
    std::size_t built, truth;
  };
  std::vector<Pair> pairs;
  for (std::size_t b = 0; b < map.cabinets.size(); ++b) {
    const Cabinet& c = map.cabinets[b];
    if (!c.size.allFinite()) continue;
    const Eigen::Vector3d centre = T * c.T_world_box.translation();
    for (std::size_t t = 0; t < cabinets.size(); ++t) {
      const truth::Object& o = *cabinets[t];
      const Eigen::Vector3d local = o.pose.inverse() * centre;
      if ((local.cwiseAbs() - 0.5 * o.dimensions).maxCoeff() > 0) continue;
      pairs.push_back({(centre - o.pose.translation()).norm(), b, t});
    }
  }
  std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) {
    return a.dist < b.dist ||
           (a.dist == b.dist && (a.built < b.built || (a.built == b.built && a.truth < b.truth)));
  });
  std::vector<bool> btaken(map.cabinets.size(), false), ctaken(cabinets.size(), false);
  for (const Pair& p : pairs) {
    if (btaken[p.built] || ctaken[p.truth]) continue;
    btaken[p.built] = ctaken[p.truth] = true;
    const Cabinet& c = map.cabinets[p.built];
    const truth::Object& o = *cabinets[p.truth];
    const Eigen::Matrix3d axes = o.pose.linear().transpose() * T.linear() * c.T_world_box.linear();
    ++s.matched_cabinets;
    s.cabinet_position_errors.push_back(p.dist);
    for (int i = 0; i < 3; ++i) {
      const double extent = axes.col(i).cwiseAbs().dot(o.dimensions);
      s.cabinet_size_errors[i].push_back(std::abs(c.size[i] - extent));
    }
  }
  return s;
}

}  // namespace somkb::mapping
