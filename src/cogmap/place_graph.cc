// SPDX-License-Identifier: BSD-3-Clause
//
// Places, doors, object nodes and relations with their belief propagation.
#include "somkb/cogmap/place_graph.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace somkb::cogmap {

double WrapAngle(double a) {
  a = std::remainder(a, 2 * std::numbers::pi);
  return a <= -std::numbers::pi ? a + 2 * std::numbers::pi : a;
}

Eigen::Vector2d Pose2::Apply(const Eigen::Vector2d& p) const {
  const double c = std::cos(theta), s = std::sin(theta);
  return {x + c * p.x() - s * p.y(), y + s * p.x() + c * p.y()};
}

Pose2 Pose2::RelativeTo(const Pose2& frame) const {
  const double c = std::cos(frame.theta), s = std::sin(frame.theta);
  const double dx = x - frame.x, dy = y - frame.y;
  return {c * dx + s * dy, -s * dx + c * dy, WrapAngle(theta - frame.theta)};
}

ObjectEstimate ObjectFromMeasurement(const Pose2& robot_in_place,
                                     const Eigen::Matrix3d& P1,
                                     const Eigen::Isometry3d& robot_T_camera,
                                     const Eigen::Vector3d& p_camera,
                                     const Eigen::Matrix3d& P2) {
  const double c = std::cos(robot_in_place.theta), s = std::sin(robot_in_place.theta);
  Eigen::Matrix3d Rz;
  Rz << c, -s, 0, s, c, 0, 0, 0, 1;
  const Eigen::Vector3d q = robot_T_camera * p_camera;  // robot frame
  ObjectEstimate e;
  e.position = Rz * q + Eigen::Vector3d(robot_in_place.x, robot_in_place.y, 0);
  e.F1 << 1, 0, -s * q.x() - c * q.y(),  //
      0, 1, c * q.x() - s * q.y(),       //
      0, 0, 0;
  e.F2 = Rz * robot_T_camera.linear();
  e.covariance = e.F1 * P1 * e.F1.transpose() + e.F2 * P2 * e.F2.transpose();
  return e;
}

Eigen::Matrix3d StereoPointCovariance(const Eigen::Vector3d& p,
                                      double focal_px,
                                      double baseline_m,
                                      double sigma_px) {
  // X = (u - cx) Z / f, Y = (v - cy) Z / f, Z = f b / d.
  const double Z = p.z();
  const double d = focal_px * baseline_m / Z;
  Eigen::Matrix3d J;
  J << Z / focal_px, 0, -p.x() / d,  //
      0, Z / focal_px, -p.y() / d,   //
      0, 0, -Z / d;
  return sigma_px * sigma_px * J * J.transpose();
}

Eigen::Isometry3d DefaultCameraMount() {
  // Optical axes (x right, y down, z forward) in the robot frame (x ahead, z up).
  Eigen::Matrix3d R;
  R.col(0) = Eigen::Vector3d(0, -1, 0);
  R.col(1) = Eigen::Vector3d(0, 0, -1);
  R.col(2) = Eigen::Vector3d(1, 0, 0);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  T.translation() = Eigen::Vector3d(0.1, 0, 1.2);
  return T;
}

Eigen::Matrix3d RelationJacobian(const Eigen::Vector3d& delta) {
  const double rho2 = delta.x() * delta.x() + delta.y() * delta.y();
  const double rho = std::sqrt(rho2);
  const double d2 = rho2 + delta.z() * delta.z();
  const double d = std::sqrt(d2);
  Eigen::Matrix3d J = Eigen::Matrix3d::Zero();
  if (d == 0) return J;
  J.row(0) = delta.transpose() / d;
  if (rho > 1e-9) {
    J.row(1) << -delta.y() / rho2, delta.x() / rho2, 0;
    J.row(2) << -delta.x() * delta.z() / (d2 * rho), -delta.y() * delta.z() / (d2 * rho), rho / d2;
  }
  return J;
}

Relation ComputeRelation(const ObjectNode& o1, const ObjectNode& o2) {
  Relation r;
  const Eigen::Vector3d delta = o2.position - o1.position;
  const double rho = std::hypot(delta.x(), delta.y());
  r.f << delta.norm(), rho > 1e-9 ? std::atan2(delta.y(), delta.x()) : 0.0,
      std::atan2(delta.z(), rho);
  const Eigen::Matrix3d F2 = RelationJacobian(delta);
  const Eigen::Matrix3d F1 = -F2;
  r.covariance = F1 * o1.covariance * F1.transpose() + F2 * o2.covariance * F2.transpose();
  if (rho <= 1e-9) r.covariance(1, 1) = std::numbers::pi * std::numbers::pi;
  r.existence = std::min(o1.existence, o2.existence);
  return r;
}

void Place::RebuildRelations() {
  relations.clear();
  relations.reserve(objects.size() * (objects.size() - (objects.empty() ? 0 : 1)) / 2);
  for (size_t i = 0; i < objects.size(); ++i) {
    for (size_t j = i + 1; j < objects.size(); ++j) {
      Relation r = ComputeRelation(objects[i], objects[j]);
      r.a = static_cast<int>(i);
      r.b = static_cast<int>(j);
      relations.push_back(r);
    }
  }
}

int Door::SideOf(const Eigen::Vector2d& p) const {
  const Eigen::Vector2d ab = b - a, ap = p - a;
  return ab.x() * ap.y() - ab.y() * ap.x() >= 0 ? 0 : 1;
}

Pose2 PlaceReferenceAtDoor(const Eigen::Vector2d& a,
                           const Eigen::Vector2d& b,
                           const Eigen::Vector2d& crossing_direction) {
  const Eigen::Vector2d mid = 0.5 * (a + b);
  Eigen::Vector2d normal(-(b - a).y(), (b - a).x());
  if (normal.dot(crossing_direction) < 0) normal = -normal;
  // Turning anticlockwise from the direction of travel, the end left of it
  // comes first.
  auto left_of = [&](const Eigen::Vector2d& p) {
    const Eigen::Vector2d v = p - mid;
    return normal.x() * v.y() - normal.y() * v.x() > 0;
  };
  const Eigen::Vector2d ref = left_of(a) ? a : b;
  return {ref.x(), ref.y(), std::atan2(normal.y(), normal.x())};
}

}  // namespace somkb::cogmap
