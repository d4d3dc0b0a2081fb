// SPDX-License-Identifier: BSD-3-Clause
//
// The object-based cognitive map of a floor (Vasudevan et al. 2007): places
// (rooms, corridors) joined by doors, each place a probabilistic graph of the
// objects seen in it. Every object has a position in its place's reference
// frame with a covariance (propagated through the Jacobians of the
// robot-pose -> camera-mount -> measurement chain) and an existence belief;
// relations between objects (3-D distance, azimuth, elevation) carry the
// covariance Bel1 = F1 P1 F1' + F2 P2 F2' and the existence Bel2 = min(e1, e2).
//
// Thread safety: plain values; no shared state.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <map>
#include <string>
#include <vector>

namespace somkb::cogmap {

// A planar pose: position (m) and heading (rad, anticlockwise from +x).
struct Pose2 {
  double x = 0;
  double y = 0;
  double theta = 0;

  // The point p (in this pose's frame) in the parent frame.
  Eigen::Vector2d Apply(const Eigen::Vector2d& p) const;
  // This pose seen from `frame` (both in the same parent frame): frame^-1 * this.
  Pose2 RelativeTo(const Pose2& frame) const;
};

// Wraps an angle to (-pi, pi].
double WrapAngle(double a);

// An object's position estimate in a place frame, with the Jacobians of the
// chain that produced it (kept for tests and for callers that fuse later).
struct ObjectEstimate {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // m, place frame (z up)
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d F1 = Eigen::Matrix3d::Zero();  // d position / d (x, y, theta) of the robot
  Eigen::Matrix3d F2 = Eigen::Matrix3d::Zero();  // d position / d camera-frame point
};

// X_o = M_RO * M_CR * X_c: the camera-frame point `p_camera` (covariance P2)
// seen by a robot at `robot_in_place` (covariance P1 over x, y, theta) whose
// camera sits at `robot_T_camera`; P_O = F1 P1 F1' + F2 P2 F2'. The mount is
// taken as calibrated (exact).
ObjectEstimate ObjectFromMeasurement(const Pose2& robot_in_place,
                                     const Eigen::Matrix3d& P1,
                                     const Eigen::Isometry3d& robot_T_camera,
                                     const Eigen::Vector3d& p_camera,
                                     const Eigen::Matrix3d& P2);

// Covariance of a stereo-triangulated point p (optical frame: x right, y down,
// z forward) from pixel noise sigma_px on u, v and disparity, for a rig of
// focal length focal_px and baseline baseline_m (Jacobian of (u, v, d) -> X).
Eigen::Matrix3d StereoPointCovariance(const Eigen::Vector3d& p,
                                      double focal_px,
                                      double baseline_m,
                                      double sigma_px);

// The camera mount used by the simulator and by `somkb cogmap run` unless a
// detections file says otherwise: optical frame 0.1 m ahead of the robot
// centre, 1.2 m up, looking along the robot's heading.
Eigen::Isometry3d DefaultCameraMount();

// One node of a place graph.
struct ObjectNode {
  int id = 0;                                          // unique in its map
  std::string type;                                    // "mug", "shelf", ...
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // m, place frame
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity();
  double existence = 0;  // belief in (0, 1]
  int observations = 0;  // detections fused into it
};

// The relative spatial information between two objects of a place.
struct Relation {
  int a = 0;                                    // index of the first object in Place::objects
  int b = 0;                                    // index of the second
  Eigen::Vector3d f = Eigen::Vector3d::Zero();  // distance (m), azimuth, elevation (rad)
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  // Bel1
  double existence = 0;                                  // Bel2
};

// f(X1, X2) = (|X2 - X1|, atan2(dy, dx), atan2(dz, |dxy|)) with Bel1 and Bel2.
// A vertical pair has no azimuth: it gets 0 with a variance of pi^2.
Relation ComputeRelation(const ObjectNode& o1, const ObjectNode& o2);

// The Jacobian d f / d (X2 - X1) of ComputeRelation (F2; F1 is its negative).
Eigen::Matrix3d RelationJacobian(const Eigen::Vector3d& delta);

// A place: its category, its reference frame (fixed at a door end, see
// PlaceReferenceAtDoor) and its object graph.
struct Place {
  int id = 0;
  std::string category;        // "" while unknown
  double category_belief = 0;  // the classifier's belief when it decided
  // The classifier's posterior over the categories after the latest visit
  // that decided one (the first visit's when none did).
  std::map<std::string, double> category_beliefs;
  Pose2 reference;  // place frame in the map (world) frame
  std::vector<ObjectNode> objects;
  std::vector<Relation> relations;  // every pair, rebuilt by RebuildRelations
  std::vector<int> doors;           // ids of the doors on its border
  int visits = 0;

  // Recomputes every pairwise relation from the objects.
  void RebuildRelations();
};

// A door: its two ends in the map frame and the places it joins, one on each
// side of the line a -> b (side 0: left of a -> b, side 1: right).
struct Door {
  int id = 0;
  Eigen::Vector2d a = Eigen::Vector2d::Zero();  // m, map frame
  Eigen::Vector2d b = Eigen::Vector2d::Zero();
  double width = 0;          // m, |b - a|
  int places[2] = {-1, -1};  // place ids; -1 not known yet

  Eigen::Vector2d Centre() const { return 0.5 * (a + b); }
  // 0 if p is left of a -> b, else 1.
  int SideOf(const Eigen::Vector2d& p) const;
};

// The reference frame of the place entered through the door (a, b) when
// crossing it along `crossing_direction`: at the door end met first turning
// anticlockwise (the left end, seen in the direction of travel), x along the
// direction of travel projected on the door's normal.
Pose2 PlaceReferenceAtDoor(const Eigen::Vector2d& a,
                           const Eigen::Vector2d& b,
                           const Eigen::Vector2d& crossing_direction);

}  // namespace somkb::cogmap
