// SPDX-License-Identifier: BSD-3-Clause
#include "somkb/cogmap/place_graph.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace somkb::cogmap {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(ObjectFromMeasurementTest, PropagatesRobotAndMeasurementCovariance) {
  // Robot at (1, 2) facing +y, camera frame = robot frame, point 1 m ahead and
  // 0.5 m up: in the place frame it is at (1, 3, 0.5). By hand:
  // F1 = [1 0 -1; 0 1 0; 0 0 0], F2 = Rz(90 deg), so
  // P_O = diag(0.01 + 0.0025, 0.04, 0) + diag(0.0004, 0.0001, 0.0009).
  const Pose2 robot{1, 2, kPi / 2};
  const Eigen::Matrix3d P1 = Eigen::Vector3d(0.01, 0.04, 0.0025).asDiagonal();
  const Eigen::Matrix3d P2 = Eigen::Vector3d(0.0001, 0.0004, 0.0009).asDiagonal();
  const ObjectEstimate e = ObjectFromMeasurement(robot, P1, Eigen::Isometry3d::Identity(),
                                                 Eigen::Vector3d(1, 0, 0.5), P2);
  EXPECT_NEAR((e.position - Eigen::Vector3d(1, 3, 0.5)).norm(), 0, 1e-12);
  Eigen::Matrix3d F1;
  F1 << 1, 0, -1, 0, 1, 0, 0, 0, 0;
  EXPECT_NEAR((e.F1 - F1).norm(), 0, 1e-12);
  const Eigen::Matrix3d expected = Eigen::Vector3d(0.0129, 0.0401, 0.0009).asDiagonal();
  EXPECT_NEAR((e.covariance - expected).norm(), 0, 1e-12) << e.covariance;
}

TEST(ObjectFromMeasurementTest, JacobiansMatchFiniteDifferences) {
  const Pose2 robot{0.3, -1.2, 0.7};
  const Eigen::Isometry3d mount = DefaultCameraMount();
  const Eigen::Vector3d pc(0.4, -0.2, 2.5);
  const ObjectEstimate e = ObjectFromMeasurement(robot, Eigen::Matrix3d::Identity(), mount, pc,
                                                 Eigen::Matrix3d::Identity());
  const double h = 1e-6;
  for (int k = 0; k < 3; ++k) {
    Pose2 r2 = robot;
    (k == 0 ? r2.x : k == 1 ? r2.y : r2.theta) += h;
    Eigen::Vector3d pc2 = pc;
    pc2[k] += h;
    const Eigen::Matrix3d Z = Eigen::Matrix3d::Zero();
    const Eigen::Vector3d d1 =
        (ObjectFromMeasurement(r2, Z, mount, pc, Z).position - e.position) / h;
    const Eigen::Vector3d d2 =
        (ObjectFromMeasurement(robot, Z, mount, pc2, Z).position - e.position) / h;
    EXPECT_NEAR((d1 - e.F1.col(k)).norm(), 0, 1e-5) << "robot coordinate " << k;
    EXPECT_NEAR((d2 - e.F2.col(k)).norm(), 0, 1e-5) << "camera coordinate " << k;
  }
}

TEST(ObjectFromMeasurementTest, DefaultMountLooksAlongTheHeading) {
  // 2 m along the optical axis from a robot at the origin facing +x: (2.1, 0, 1.2).
  const ObjectEstimate e =
      ObjectFromMeasurement(Pose2{}, Eigen::Matrix3d::Zero(), DefaultCameraMount(),
                            Eigen::Vector3d(0, 0, 2), Eigen::Matrix3d::Zero());
  EXPECT_NEAR((e.position - Eigen::Vector3d(2.1, 0, 1.2)).norm(), 0, 1e-12);
}

TEST(StereoPointCovarianceTest, DepthVarianceGrowsWithDepthSquared) {
  // f = 500 px, b = 0.1 m, Z = 2 m: disparity 25 px; sigma_Z = Z / d = 0.08 m,
  // sigma_X = Z / f = 0.004 m for one pixel of noise.
  const Eigen::Matrix3d P = StereoPointCovariance(Eigen::Vector3d(0, 0, 2), 500, 0.1, 1.0);
  EXPECT_NEAR(P(2, 2), 0.0064, 1e-12);
  EXPECT_NEAR(P(0, 0), 1.6e-5, 1e-12);
  EXPECT_NEAR(P(0, 2), 0, 1e-12);
}

TEST(RelationTest, DistanceAngleAndBeliefsByHand) {
  // (0,0,0) -> (3,4,0): d = 5, azimuth atan2(4, 3), elevation 0. With
  // P1 = P2 = 0.01 I, Bel1 = 0.02 J J' = diag(0.02, 0.02/25, 0.02 * 0.04).
  ObjectNode o1, o2;
  o1.position = Eigen::Vector3d(0, 0, 0);
  o2.position = Eigen::Vector3d(3, 4, 0);
  o1.covariance = o2.covariance = 0.01 * Eigen::Matrix3d::Identity();
  o1.existence = 0.9;
  o2.existence = 0.7;
  const Relation r = ComputeRelation(o1, o2);
  EXPECT_NEAR(r.f[0], 5, 1e-12);
  EXPECT_NEAR(r.f[1], std::atan2(4, 3), 1e-12);
  EXPECT_NEAR(r.f[2], 0, 1e-12);
  EXPECT_NEAR(r.covariance(0, 0), 0.02, 1e-12);
  EXPECT_NEAR(r.covariance(1, 1), 0.0008, 1e-12);
  EXPECT_NEAR(r.covariance(2, 2), 0.0008, 1e-12);
  EXPECT_NEAR(r.covariance(0, 1), 0, 1e-12);
  EXPECT_DOUBLE_EQ(r.existence, 0.7);
}

TEST(RelationTest, JacobianMatchesFiniteDifferences) {
  const Eigen::Vector3d delta(1.2, -0.7, 0.4);
  auto f = [](const Eigen::Vector3d& d) {
    const double rho = std::hypot(d.x(), d.y());
    return Eigen::Vector3d(d.norm(), std::atan2(d.y(), d.x()), std::atan2(d.z(), rho));
  };
  const Eigen::Matrix3d J = RelationJacobian(delta);
  for (int k = 0; k < 3; ++k) {
    Eigen::Vector3d d2 = delta;
    d2[k] += 1e-7;
    EXPECT_NEAR(((f(d2) - f(delta)) / 1e-7 - J.col(k)).norm(), 0, 1e-5) << k;
  }
}

TEST(PlaceTest, RebuildRelationsMakesEveryPair) {
  Place p;
  for (int i = 0; i < 4; ++i) {
    ObjectNode o;
    o.position = Eigen::Vector3d(i, 0, 0);
    o.existence = 1;
    p.objects.push_back(o);
  }
  p.RebuildRelations();
  ASSERT_EQ(p.relations.size(), 6u);
  EXPECT_NEAR(p.relations.back().f[0], 1, 1e-12);  // objects 2 and 3
}

TEST(PlaceReferenceTest, LeftEndOfTheDoorInTheDirectionOfTravel) {
  const Eigen::Vector2d a(0, 0), b(1, 0);
  // Travelling +y, the left end is the one at smaller x.
  Pose2 r = PlaceReferenceAtDoor(a, b, Eigen::Vector2d(0.2, 1));
  EXPECT_NEAR(r.x, 0, 1e-12);
  EXPECT_NEAR(r.theta, kPi / 2, 1e-12);
  // Travelling -y, the left end is b and the frame faces -y.
  r = PlaceReferenceAtDoor(a, b, Eigen::Vector2d(0, -1));
  EXPECT_NEAR(r.x, 1, 1e-12);
  EXPECT_NEAR(r.theta, -kPi / 2, 1e-12);
}

TEST(PoseTest, RelativeToInvertsApply) {
  const Pose2 frame{2, 1, 0.5};
  const Pose2 p{3, 4, 1.0};
  const Pose2 rel = p.RelativeTo(frame);
  const Eigen::Vector2d back = frame.Apply(Eigen::Vector2d(rel.x, rel.y));
  EXPECT_NEAR(back.x(), 3, 1e-12);
  EXPECT_NEAR(back.y(), 4, 1e-12);
  EXPECT_NEAR(rel.theta, 0.5, 1e-12);
}

TEST(DoorTest, SidesOfTheDoorLine) {
  Door d;
  d.a = Eigen::Vector2d(0, 0);
  d.b = Eigen::Vector2d(1, 0);
  EXPECT_EQ(d.SideOf(Eigen::Vector2d(0.5, 1)), 0);
  EXPECT_EQ(d.SideOf(Eigen::Vector2d(0.5, -1)), 1);
}

}  // namespace
}  // namespace somkb::cogmap
