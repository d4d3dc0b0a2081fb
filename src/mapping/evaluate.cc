// SPDX-License-Identifier: BSD-3-Clause
//
// The interpretation's evaluator (see evaluate.h).
#include "somkb/mapping/evaluate.h"

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>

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

Eigen::Vector3d Vec(const nlohmann::json& j) {
  return {j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>()};
}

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
  std::ifstream in(truth_path);
  if (!in) return IOError(truth_path + ": cannot read the truth; pass CAPTURE/truth.json");
  std::vector<TruthFront> fronts;
  std::vector<TruthHandle> handles;
  try {
    const nlohmann::json j = nlohmann::json::parse(in);
    std::map<std::string, std::string> klass;
    for (const auto& o : j.at("objects")) klass[o.at("id")] = o.at("class");
    for (const auto& o : j.at("objects")) {
      const std::string c = o.at("class");
      if (c != "Door" && c != "Drawer") continue;
      TruthFront f;
      const auto& q = o.at("pose").at("orientation");
      const Eigen::Quaterniond rot(q.at(3).get<double>(), q.at(0).get<double>(),
                                   q.at(1).get<double>(), q.at(2).get<double>());
      const Eigen::Vector3d dims = Vec(o.at("dimensions"));
      // The simulator's fronts face +y of their box.
      f.centre = Vec(o.at("pose").at("position")) + rot * Eigen::Vector3d(0, 0.5 * dims.y(), 0);
      f.x_axis = rot * Eigen::Vector3d::UnitX();
      f.y_axis = rot * Eigen::Vector3d::UnitZ();
      f.width = dims.x();
      f.height = dims.z();
      const std::string parent = o.value("parent", nlohmann::json()).is_string()
                                     ? klass[o.at("parent").get<std::string>()]
                                     : "";
      f.klass = c == "Drawer" ? FrontClass::kDrawer
                : (parent == "Oven" || parent == "Dishwasher" || parent == "Refrigerator")
                    ? FrontClass::kAppliance
                    : FrontClass::kDoor;
      fronts.push_back(f);
    }
    for (const auto& h : j.at("handles"))
      handles.push_back({Vec(h.at("pose").at("position")), h.value("specular", false)});
  } catch (const std::exception& e) {
    return CorruptionError(truth_path + ": not a simulator truth.json (" + e.what() + ")");
  }
  InterpretScore s;
  s.truth_fronts = static_cast<int>(fronts.size());
  s.built_fronts = static_cast<int>(map.fronts.size());
  s.truth_handles = static_cast<int>(handles.size());
  s.built_handles = static_cast<int>(map.handles.size());
  s.cabinets = static_cast<int>(map.cabinets.size());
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
  return s;
}

}  // namespace somkb::mapping
