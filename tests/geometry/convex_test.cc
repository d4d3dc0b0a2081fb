// SPDX-License-Identifier: BSD-3-Clause
#include "somkb/geometry/convex.h"

#include <gtest/gtest.h>

#include <random>

#include "geometry/box_test_util.h"
#include "somkb/geometry/oriented_box.h"

namespace somkb::geometry {
namespace {

std::vector<Eigen::Vector3d> CornerSet(const OrientedBox& box) {
  const auto c = box.Corners();
  return {c.begin(), c.end()};
}

OrientedBox Resized(OrientedBox box, double by) {
  box.size.array() += 2 * by;
  return box;
}

// libccd's GJK on the boxes' corners against the exact separating-axis test,
// on random boxes; pairs within 1e-6 m of touching are left out (GJK decides
// them within its tolerance either way).
TEST(ConvexTest, GjkOnCornersAgreesWithSeparatingAxisOnRandomBoxes) {
  std::mt19937 rng(3);
  int overlapping = 0;
  int separate = 0;
  for (int trial = 0; trial < 5000; ++trial) {
    const OrientedBox a = testing::RandomBox(rng);
    const OrientedBox b = testing::RandomBox(rng);
    const bool sat = Overlap(a, b);
    if (Overlap(Resized(a, 1e-6), Resized(b, 1e-6)) !=
        Overlap(Resized(a, -1e-6), Resized(b, -1e-6))) {
      continue;
    }
    ASSERT_EQ(ConvexOverlap(CornerSet(a), CornerSet(b)), sat) << "trial " << trial;
    const auto pen = ConvexPenetration(CornerSet(a), CornerSet(b));
    ASSERT_EQ(pen.has_value(), sat) << "trial " << trial;
    (sat ? overlapping : separate)++;
  }
  // Both answers occur often: the comparison is not one-sided.
  EXPECT_GT(overlapping, 1000);
  EXPECT_GT(separate, 1000);
}

TEST(ConvexTest, PenetrationOfAxisAlignedBoxesIsTheirOverlapDepth) {
  const auto unit = OrientedBox::FromTranslationQuaternion(
      Eigen::Vector3d::Zero(), Eigen::Quaterniond::Identity(), Eigen::Vector3d(1, 1, 1));
  const auto shifted = OrientedBox::FromTranslationQuaternion(
      Eigen::Vector3d(0.9, 0.05, 0), Eigen::Quaterniond::Identity(), Eigen::Vector3d(1, 1, 1));
  const auto pen = ConvexPenetration(CornerSet(unit), CornerSet(shifted));
  ASSERT_TRUE(pen.has_value());
  EXPECT_NEAR(pen->depth, 0.1, 1e-6);
  EXPECT_NEAR(std::abs(pen->direction.x()), 1, 1e-6);
}

TEST(ConvexTest, HullOfAPointSetAgainstABox) {
  // A handle-like bar of points in front of a front panel 2 cm thick.
  const auto front = OrientedBox::FromTranslationQuaternion(
      Eigen::Vector3d::Zero(), Eigen::Quaterniond::Identity(), Eigen::Vector3d(0.02, 0.6, 0.7));
  std::vector<Eigen::Vector3d> handle;
  for (int i = 0; i <= 10; ++i) {
    const double y = -0.1 + 0.02 * i;
    handle.emplace_back(0.04, y, 0.2);
    handle.emplace_back(0.06, y, 0.2);
    handle.emplace_back(0.05, y, 0.21);
  }
  EXPECT_FALSE(ConvexOverlap(handle, CornerSet(front)));
  EXPECT_FALSE(ConvexPenetration(handle, CornerSet(front)).has_value());
  for (auto& p : handle) p.x() -= 0.035;  // mounted 0.5 cm into the panel
  EXPECT_TRUE(ConvexOverlap(handle, CornerSet(front)));
  const auto pen = ConvexPenetration(handle, CornerSet(front));
  ASSERT_TRUE(pen.has_value());
  EXPECT_NEAR(pen->depth, 0.005, 1e-6);
  EXPECT_FALSE(ConvexOverlap({}, CornerSet(front)));
}

}  // namespace
}  // namespace somkb::geometry
