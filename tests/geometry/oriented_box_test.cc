// SPDX-License-Identifier: BSD-3-Clause
#include "somkb/geometry/oriented_box.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "geometry/box_test_util.h"

namespace somkb::geometry {
namespace {

OrientedBox Box(Eigen::Vector3d c, Eigen::Vector3d size, double yaw = 0) {
  return OrientedBox::FromTranslationQuaternion(
      c, Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ())), size);
}

TEST(OrientedBoxTest, CornersVolumeAndContains) {
  const OrientedBox b = Box({1, 2, 3}, {2, 4, 6}, M_PI / 2);
  EXPECT_DOUBLE_EQ(b.Volume(), 48);
  // Corner 1 is (+1, -2, -3) in the box frame; the yaw turns box x to world
  // +y and box y to world -x.
  EXPECT_TRUE(b.Corners()[1].isApprox(Eigen::Vector3d(1 + 2, 2 + 1, 0), 1e-12));
  EXPECT_TRUE(b.Contains({1, 2 + 0.99, 3}));
  EXPECT_TRUE(b.Contains({1 + 1.99, 2, 3}));  // world x is the box's y: half width 2
  EXPECT_FALSE(b.Contains({1 + 2.01, 2, 3}));
  EXPECT_FALSE(b.Contains({1, 2 + 1.05, 3}));
  EXPECT_TRUE(b.Contains({1, 2 + 1.05, 3}, 0.1));
}

TEST(OrientedBoxTest, IoUOfKnownConfigurations) {
  const OrientedBox unit = Box({0, 0, 0}, {1, 1, 1});
  EXPECT_NEAR(IoU(unit, unit), 1, 1e-12);
  // Shifted by half a side: intersection 1/2, union 3/2.
  EXPECT_NEAR(IoU(unit, Box({0.5, 0, 0}, {1, 1, 1})), 1.0 / 3, 1e-12);
  // A box inside another: the inner volume over the outer.
  EXPECT_NEAR(IoU(unit, Box({0.1, 0, 0}, {0.5, 0.5, 0.5})), 0.125, 1e-12);
  // Face to face: touching, no volume.
  EXPECT_NEAR(IntersectionVolume(unit, Box({1, 0, 0}, {1, 1, 1})), 0, 1e-12);
  EXPECT_EQ(IoU(unit, Box({3, 0, 0}, {1, 1, 1})), 0);
  // A unit square and itself turned 45 degrees share a regular octagon of
  // area 2 (sqrt 2 - 1).
  const double octagon = 2 * (std::sqrt(2.0) - 1);
  EXPECT_NEAR(IntersectionVolume(unit, Box({0, 0, 0}, {1, 1, 1}, M_PI / 4)), octagon, 1e-12);
  EXPECT_NEAR(IoU(unit, Box({0, 0, 0}, {1, 1, 1}, M_PI / 4)), octagon / (2 - octagon), 1e-12);
}

// Boxes whose faces coincide (a map matched against itself): clipping faces
// against each other is ill-posed there, so parallel boxes take the exact
// interval product.
TEST(OrientedBoxTest, IoUOfCoincidentFacesIsExact) {
  const OrientedBox drawer = Box({2.31, 0.57, 0.72}, {0.45, 0.6, 0.18}, 0.3);
  EXPECT_NEAR(IoU(drawer, drawer), 1, 1e-12);
  // The same box described turned a quarter turn, with depth and width swapped.
  const OrientedBox turned = Box({2.31, 0.57, 0.72}, {0.6, 0.45, 0.18}, 0.3 + M_PI / 2);
  EXPECT_NEAR(IoU(drawer, turned), 1, 1e-9);
  // Half of it, sharing three faces.
  OrientedBox half = drawer;
  half.size.x() *= 0.5;
  half.pose.translation() += drawer.pose.linear() * Eigen::Vector3d(0.25 * drawer.size.x(), 0, 0);
  EXPECT_NEAR(IoU(drawer, half), 0.5, 1e-9);
}

TEST(OrientedBoxTest, IntersectionVolumeAgreesWithSampling) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> unit(0, 1);
  int compared = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const OrientedBox a = testing::RandomBox(rng, 0.4);
    const OrientedBox b = testing::RandomBox(rng, 0.4);
    const double exact = IntersectionVolume(a, b);
    EXPECT_EQ(IntersectionVolume(b, a) > 0, exact > 0);
    EXPECT_NEAR(IntersectionVolume(b, a), exact, 1e-9);
    // Sample a's volume: the share of points inside b estimates exact / |a|.
    constexpr int kSamples = 20000;
    int inside = 0;
    for (int s = 0; s < kSamples; ++s) {
      const Eigen::Vector3d local(unit(rng) - 0.5, unit(rng) - 0.5, unit(rng) - 0.5);
      if (b.Contains(a.pose * local.cwiseProduct(a.size))) ++inside;
    }
    const double estimate = a.Volume() * inside / kSamples;
    // Four binomial standard deviations of the estimate.
    const double p = static_cast<double>(inside) / kSamples;
    const double sigma = a.Volume() * std::sqrt(p * (1 - p) / kSamples);
    EXPECT_NEAR(exact, estimate, 4 * sigma + 1e-6) << "trial " << trial;
    if (exact > 0) ++compared;
  }
  EXPECT_GT(compared, 20);  // the random boxes overlap often enough to test
}

TEST(OrientedBoxTest, OverlapAgreesWithSampledPointsAndTouchingCounts) {
  const OrientedBox unit = Box({0, 0, 0}, {1, 1, 1});
  EXPECT_TRUE(Overlap(unit, Box({1, 0, 0}, {1, 1, 1})));  // face to face
  EXPECT_FALSE(Overlap(unit, Box({1.001, 0, 0}, {1, 1, 1})));
  // Turned 45 degrees about z, corner towards the unit box: its corner is at
  // x = c - sqrt(2)/2, so it touches from c = 0.5 + sqrt(2)/2.
  const double touch = 0.5 + std::sqrt(0.5);
  EXPECT_TRUE(Overlap(unit, Box({touch - 1e-6, 0, 0}, {1, 1, 1}, M_PI / 4)));
  EXPECT_FALSE(Overlap(unit, Box({touch + 1e-6, 0, 0}, {1, 1, 1}, M_PI / 4)));
  // Edge against edge, which only a cross-product axis separates.
  const OrientedBox edge = OrientedBox::FromTranslationQuaternion(
      Eigen::Vector3d(0, 0, 0),
      Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 4, Eigen::Vector3d::UnitX())),
      Eigen::Vector3d(1, 1, 1));
  const OrientedBox other = OrientedBox::FromTranslationQuaternion(
      Eigen::Vector3d(0, 0, std::sqrt(2.0) + 1e-3),
      Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 4, Eigen::Vector3d::UnitY())),
      Eigen::Vector3d(1, 1, 1));
  EXPECT_FALSE(Overlap(edge, other));
  std::mt19937 rng(11);
  for (int trial = 0; trial < 200; ++trial) {
    const OrientedBox a = testing::RandomBox(rng);
    const OrientedBox b = testing::RandomBox(rng);
    // A positive intersection volume implies overlap, and no overlap no volume.
    if (IntersectionVolume(a, b) > 1e-9) {
      EXPECT_TRUE(Overlap(a, b)) << trial;
    }
    if (!Overlap(a, b)) {
      EXPECT_EQ(IntersectionVolume(a, b), 0) << trial;
    }
  }
}

}  // namespace
}  // namespace somkb::geometry
