// SPDX-License-Identifier: BSD-3-Clause
#include "somkb/geometry/convex.h"

#include <ccd/ccd.h>
#include <ccd/vec3.h>

#include <limits>

namespace somkb::geometry {
namespace {

using Points = std::vector<Eigen::Vector3d>;

// Support point of a point set: the point farthest along `dir`.
void Support(const void* obj, const ccd_vec3_t* dir, ccd_vec3_t* out) {
  const Points& pts = *static_cast<const Points*>(obj);
  const Eigen::Vector3d d(ccdVec3X(dir), ccdVec3Y(dir), ccdVec3Z(dir));
  double best = -std::numeric_limits<double>::infinity();
  const Eigen::Vector3d* arg = &pts.front();
  for (const Eigen::Vector3d& p : pts) {
    const double s = p.dot(d);
    if (s > best) {
      best = s;
      arg = &p;
    }
  }
  ccdVec3Set(out, arg->x(), arg->y(), arg->z());
}

// MPR starts from a point inside each shape: the mean of its points.
void Center(const void* obj, ccd_vec3_t* out) {
  const Points& pts = *static_cast<const Points*>(obj);
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : pts) c += p;
  c /= static_cast<double>(pts.size());
  ccdVec3Set(out, c.x(), c.y(), c.z());
}

ccd_t Config() {
  ccd_t ccd;
  CCD_INIT(&ccd);
  ccd.support1 = Support;
  ccd.support2 = Support;
  ccd.center1 = Center;
  ccd.center2 = Center;
  ccd.max_iterations = 200;
  ccd.epa_tolerance = 1e-9;
  ccd.mpr_tolerance = 1e-9;
  return ccd;
}

}  // namespace

bool ConvexOverlap(const Points& a, const Points& b) {
  if (a.empty() || b.empty()) return false;
  const ccd_t ccd = Config();
  return ccdGJKIntersect(&a, &b, &ccd) != 0;
}

std::optional<Penetration> ConvexPenetration(const Points& a, const Points& b) {
  if (a.empty() || b.empty()) return std::nullopt;
  const ccd_t ccd = Config();
  ccd_real_t depth = 0;
  ccd_vec3_t dir;
  ccd_vec3_t pos;
  if (ccdMPRPenetration(&a, &b, &ccd, &depth, &dir, &pos) != 0) return std::nullopt;
  Penetration out;
  out.depth = depth;
  out.direction = Eigen::Vector3d(ccdVec3X(&dir), ccdVec3Y(&dir), ccdVec3Z(&dir));
  out.position = Eigen::Vector3d(ccdVec3X(&pos), ccdVec3Y(&pos), ccdVec3Z(&pos));
  return out;
}

}  // namespace somkb::geometry
