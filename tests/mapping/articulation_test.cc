// SPDX-License-Identifier: BSD-3-Clause
//
// Articulation learning on synthetic handle trajectories with the simulator's
// noise (5 mm, 0.5 degrees) and 10% outliers: the model type is told apart and
// its parameters are recovered within the figures' tolerances.
#include "somkb/mapping/articulation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

namespace somkb::mapping {
namespace {

using Eigen::Vector3d;
constexpr double kDeg = 3.14159265358979323846 / 180.0;

struct Synth {
  double noise_m = 0.005;
  double noise_rad = 0.5 * kDeg;
  double outlier_fraction = 0.1;
  int samples = 31;
  bool poses = true;
  unsigned seed = 7;
};

// Samples q(t) with the simulator's minimum-jerk profile, adds noise and
// replaces a fraction by outliers 5-30 cm away.
template <typename PoseOf>
std::vector<TrajectorySample> Make(const Synth& o, double q_max, PoseOf pose_of) {
  std::mt19937 rng(o.seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  std::vector<TrajectorySample> out;
  for (int i = 0; i < o.samples; ++i) {
    const double tau = static_cast<double>(i) / (o.samples - 1);
    const double q = q_max * tau * tau * tau * (10.0 - 15.0 * tau + 6.0 * tau * tau);
    Eigen::Isometry3d p = pose_of(q);
    TrajectorySample s;
    s.timestamp = 100.0 + 0.1 * i;
    s.position = p.translation() + o.noise_m * Vector3d(gauss(rng), gauss(rng), gauss(rng));
    const Vector3d axis = Vector3d(gauss(rng), gauss(rng), gauss(rng)).normalized();
    const Eigen::Matrix3d r = Eigen::AngleAxisd(o.noise_rad * gauss(rng), axis) * p.linear();
    if (i > 0 && uni(rng) < o.outlier_fraction) {
      const Vector3d dir = Vector3d(gauss(rng), gauss(rng), gauss(rng)).normalized();
      s.position += (0.05 + 0.25 * uni(rng)) * dir;
    }
    if (o.poses) s.orientation = Eigen::Quaterniond(r);
    out.push_back(s);
  }
  return out;
}

auto Drawer(const Vector3d& start, const Vector3d& dir) {
  return [=](double q) {
    Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
    p.linear() = Eigen::AngleAxisd(0.3, Vector3d::UnitZ()).toRotationMatrix();
    p.translation() = start + q * dir;
    return p;
  };
}

auto Door(const Vector3d& hinge, const Vector3d& axis, const Vector3d& handle) {
  return [=](double q) {
    const Eigen::Matrix3d r = Eigen::AngleAxisd(q, axis).toRotationMatrix();
    Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
    p.linear() = r;
    p.translation() = hinge + r * (handle - hinge);
    return p;
  };
}

double AngleDeg(const Vector3d& a, const Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) / kDeg;
}

// Distance of a point from the line through `on` along `dir`.
double DistanceToLine(const Vector3d& p, const Vector3d& on, const Vector3d& dir) {
  const Vector3d v = p - on;
  return (v - v.dot(dir.normalized()) * dir.normalized()).norm();
}

int Outliers(const ArticulationModel& m) { return m.samples - m.inliers; }

TEST(ArticulationTest, PrismaticWithNoiseAndOutliers) {
  for (bool poses : {true, false}) {
    Synth o;
    o.poses = poses;
    const Vector3d dir = Vector3d(0.1, 1.0, 0.0).normalized();
    const Vector3d start(1.0, 0.5, 0.7);
    auto r = LearnArticulation(Make(o, 0.40, Drawer(start, dir)));
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    EXPECT_EQ(r->type, JointModelType::kPrismatic) << ArticulationModelText(*r);
    EXPECT_LT(AngleDeg(r->axis, dir), 1.0);
    EXPECT_NEAR(r->upper, 0.40, 0.01);
    EXPECT_NEAR(r->lower, 0.0, 0.01);
    EXPECT_LT((r->start - start).norm(), 0.01);
    EXPECT_LT(r->rms_m, 0.012);
    EXPECT_GE(Outliers(*r), 1);  // the 10% displaced samples are found
    EXPECT_LT(r->prismatic.bic, r->revolute.bic);
    EXPECT_LT(r->prismatic.bic, r->rigid.bic);
  }
}

TEST(ArticulationTest, RevoluteVerticalAxis) {
  for (bool poses : {true, false}) {
    Synth o;
    o.poses = poses;
    const Vector3d hinge(2.0, 0.6, 0.9), axis = Vector3d::UnitZ();
    const Vector3d handle = hinge + Vector3d(0.42, 0.03, 0.0);
    auto r = LearnArticulation(Make(o, 81.0 * kDeg, Door(hinge, axis, handle)));
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    EXPECT_EQ(r->type, JointModelType::kRevolute) << ArticulationModelText(*r);
    EXPECT_LT(AngleDeg(r->axis, axis), 1.0);
    // Orientations pin the hinge; positions alone leave the centre of an
    // 81 degree arc less determined.
    const double tolerance_m = poses ? 0.01 : 0.02;
    EXPECT_LT(DistanceToLine(r->origin, hinge, axis), tolerance_m);
    EXPECT_NEAR(r->radius_m, (handle - hinge).norm(), tolerance_m);
    EXPECT_NEAR(r->upper, 81.0 * kDeg, 2.0 * kDeg);
    EXPECT_NEAR(r->lower, 0.0, 2.0 * kDeg);
    EXPECT_LT(r->revolute.bic, r->prismatic.bic);
    // The model predicts the handle where it was at a configuration.
    EXPECT_LT((r->PositionAt(0.5) - Door(hinge, axis, handle)(0.5).translation()).norm(), 0.01);
  }
}

TEST(ArticulationTest, RevoluteHorizontalAxisOpensDownward) {
  // A bottom-hinged oven door: the axis is horizontal and, signed so that
  // opening is positive, points the way the right-hand rule turns the door down.
  Synth o;
  const Vector3d hinge(0.5, 0.6, 0.3), axis = -Vector3d::UnitX();
  const Vector3d handle = hinge + Vector3d(0.0, 0.02, 0.45);
  auto r = LearnArticulation(Make(o, 80.0 * kDeg, Door(hinge, axis, handle)));
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->type, JointModelType::kRevolute) << ArticulationModelText(*r);
  EXPECT_LT(AngleDeg(r->axis, axis), 1.0);
  EXPECT_LT(DistanceToLine(r->origin, hinge, axis), 0.01);
  EXPECT_NEAR(r->upper, 80.0 * kDeg, 2.0 * kDeg);
  EXPECT_LT(
      (r->PoseAt(r->upper).translation() - Door(hinge, axis, handle)(80.0 * kDeg).translation())
          .norm(),
      0.02);
}

TEST(ArticulationTest, RigidTrajectoryStaysRigid) {
  for (bool poses : {true, false}) {
    Synth o;
    o.poses = poses;
    auto r = LearnArticulation(Make(o, 0.0, Drawer(Vector3d(1, 2, 3), Vector3d::UnitX())));
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    EXPECT_EQ(r->type, JointModelType::kRigid) << ArticulationModelText(*r);
    EXPECT_LT((r->origin - Vector3d(1, 2, 3)).norm(), 0.005);
    EXPECT_LT(r->rigid.bic, r->prismatic.bic);
    EXPECT_LT(r->rigid.bic, r->revolute.bic);
  }
}

TEST(ArticulationTest, PartialOpeningsKeepTheirType) {
  Synth o;
  const Vector3d hinge(2.0, 0.6, 0.9), axis = Vector3d::UnitZ();
  auto door =
      LearnArticulation(Make(o, 20.0 * kDeg, Door(hinge, axis, hinge + Vector3d(0.4, 0, 0))));
  ASSERT_TRUE(door.ok()) << door.status().ToString();
  EXPECT_EQ(door->type, JointModelType::kRevolute) << ArticulationModelText(*door);
  EXPECT_LT(AngleDeg(door->axis, axis), 3.0);
  EXPECT_NEAR(door->upper, 20.0 * kDeg, 2.0 * kDeg);

  // Points alone carry a 20 degree arc's curvature (5 mm sagitta at r = 0.4 m)
  // only above a tracker noise of a few millimetres.
  Synth points = o;
  points.poses = false;
  points.noise_m = 0.002;
  ArticulationOptions tracker;
  tracker.position_sigma_m = points.noise_m;
  auto arc = LearnArticulation(
      Make(points, 20.0 * kDeg, Door(hinge, axis, hinge + Vector3d(0.4, 0, 0))), tracker);
  ASSERT_TRUE(arc.ok()) << arc.status().ToString();
  EXPECT_EQ(arc->type, JointModelType::kRevolute) << ArticulationModelText(*arc);

  auto drawer = LearnArticulation(Make(o, 0.10, Drawer(Vector3d(1, 0.5, 0.7), Vector3d::UnitY())));
  ASSERT_TRUE(drawer.ok()) << drawer.status().ToString();
  EXPECT_EQ(drawer->type, JointModelType::kPrismatic) << ArticulationModelText(*drawer);
  EXPECT_NEAR(drawer->upper, 0.10, 0.01);
}

TEST(ArticulationTest, OrderOfSamplesDoesNotMatter) {
  Synth o;
  o.outlier_fraction = 0.0;
  auto samples = Make(o, 0.3, Drawer(Vector3d(0, 0, 0), Vector3d::UnitY()));
  auto a = LearnArticulation(samples);
  std::reverse(samples.begin(), samples.end());
  auto b = LearnArticulation(samples);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->type, b->type);
  EXPECT_LT(AngleDeg(a->axis, b->axis), 1e-6);  // opening direction follows time, not list order
}

TEST(ArticulationTest, DegenerateInputsGiveErrorsOrRigid) {
  Synth o;
  auto two = Make(o, 0.3, Drawer(Vector3d(0, 0, 0), Vector3d::UnitY()));
  two.resize(2);
  auto r2 = LearnArticulation(two);
  ASSERT_FALSE(r2.ok());
  EXPECT_NE(r2.status().message().find("at least 3"), std::string::npos) << r2.status().ToString();

  auto nan = Make(o, 0.3, Drawer(Vector3d(0, 0, 0), Vector3d::UnitY()));
  nan[4].position.y() = std::numeric_limits<double>::quiet_NaN();
  auto rn = LearnArticulation(nan);
  ASSERT_FALSE(rn.ok());
  EXPECT_NE(rn.status().message().find("sample 4"), std::string::npos) << rn.status().ToString();

  auto mixed = Make(o, 0.3, Drawer(Vector3d(0, 0, 0), Vector3d::UnitY()));
  mixed[3].orientation.reset();
  EXPECT_FALSE(LearnArticulation(mixed).ok());

  for (bool poses : {true, false}) {
    std::vector<TrajectorySample> same(20);
    for (std::size_t i = 0; i < same.size(); ++i) {
      same[i].timestamp = static_cast<double>(i);
      same[i].position = Vector3d(0.5, 0.5, 0.5);
      if (poses) same[i].orientation = Eigen::Quaterniond::Identity();
    }
    auto rs = LearnArticulation(same);
    ASSERT_TRUE(rs.ok()) << rs.status().ToString();
    EXPECT_EQ(rs->type, JointModelType::kRigid);
    EXPECT_EQ(rs->inliers, 20);
  }

  ArticulationOptions bad;
  bad.position_sigma_m = 0.0;
  auto rb = LearnArticulation(Make(o, 0.3, Drawer(Vector3d(0, 0, 0), Vector3d::UnitY())), bad);
  ASSERT_FALSE(rb.ok());
  EXPECT_NE(rb.status().message().find("position_sigma_m"), std::string::npos);
}

TEST(ArticulationTest, JsonNamesTheModelAndItsEvidence) {
  Synth o;
  auto r = LearnArticulation(Make(o, 0.3, Drawer(Vector3d(0, 0, 0), Vector3d::UnitY())));
  ASSERT_TRUE(r.ok());
  const std::string j = ArticulationModelJson(*r);
  EXPECT_NE(j.find("\"type\":\"prismatic\""), std::string::npos) << j;
  EXPECT_NE(j.find("\"evidence\""), std::string::npos) << j;
  EXPECT_NE(j.find("\"bic\""), std::string::npos) << j;
}

}  // namespace
}  // namespace somkb::mapping
