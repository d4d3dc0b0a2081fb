// SPDX-License-Identifier: BSD-3-Clause
#include "somkb/geometry/pose.h"

#include <gtest/gtest.h>

namespace somkb::geometry {
namespace {

TEST(PoseTest, RowMajorRoundTripKeepsRotationAndTranslation) {
  const RigidTransform pose = Eigen::Translation3d(1.5, -2, 0.25) *
                              Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized());
  const std::array<double, 16> m = ToRowMajor(pose);
  EXPECT_DOUBLE_EQ(m[3], 1.5);  // m03: x translation, row-major
  EXPECT_DOUBLE_EQ(m[7], -2);
  EXPECT_DOUBLE_EQ(m[11], 0.25);
  EXPECT_DOUBLE_EQ(m[1], pose.linear()(0, 1));
  EXPECT_DOUBLE_EQ(m[15], 1);
  EXPECT_TRUE(FromRowMajor(m).isApprox(pose, 1e-15));
}

TEST(PoseTest, LastRowIsTakenAsAffine) {
  std::array<double, 16> m{1, 0, 0, 4, 0, 1, 0, 5, 0, 0, 1, 6, 7, 8, 9, 10};
  const RigidTransform pose = FromRowMajor(m);
  EXPECT_EQ(pose.matrix().row(3), Eigen::RowVector4d(0, 0, 0, 1));
  EXPECT_EQ(pose * Eigen::Vector3d::Zero(), Eigen::Vector3d(4, 5, 6));
}

}  // namespace
}  // namespace somkb::geometry
