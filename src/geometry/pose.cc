// SPDX-License-Identifier: BSD-3-Clause
#include "somkb/geometry/pose.h"

#include <cstddef>

namespace somkb::geometry {

RigidTransform FromRowMajor(const std::array<double, 16>& m) {
  Eigen::Matrix4d mat;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) mat(r, c) = m[static_cast<size_t>(4 * r + c)];
  }
  RigidTransform pose;
  pose.matrix() = mat;
  pose.makeAffine();
  return pose;
}

std::array<double, 16> ToRowMajor(const RigidTransform& pose) {
  std::array<double, 16> m{};
  const Eigen::Matrix4d& mat = pose.matrix();
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) m[static_cast<size_t>(4 * r + c)] = mat(r, c);
  }
  m[12] = 0;
  m[13] = 0;
  m[14] = 0;
  m[15] = 1;
  return m;
}

}  // namespace somkb::geometry
