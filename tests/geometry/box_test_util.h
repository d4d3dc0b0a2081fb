// SPDX-License-Identifier: BSD-3-Clause
// Random oriented boxes shared by the box and convex tests.
#pragma once

#include <random>

#include "somkb/geometry/oriented_box.h"

namespace somkb::geometry::testing {

// A box with centre in [-spread, spread]^3, sides in [0.1, 1.5] and a uniform
// rotation.
inline OrientedBox RandomBox(std::mt19937& rng, double spread = 1) {
  std::uniform_real_distribution<double> pos(-spread, spread);
  std::uniform_real_distribution<double> side(0.1, 1.5);
  std::normal_distribution<double> gauss;
  const Eigen::Quaterniond q(gauss(rng), gauss(rng), gauss(rng), gauss(rng));
  return OrientedBox::FromTranslationQuaternion(Eigen::Vector3d(pos(rng), pos(rng), pos(rng)), q,
                                                Eigen::Vector3d(side(rng), side(rng), side(rng)));
}

}  // namespace somkb::geometry::testing
