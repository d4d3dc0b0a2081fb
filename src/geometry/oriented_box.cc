// SPDX-License-Identifier: BSD-3-Clause
#include "somkb/geometry/oriented_box.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <optional>
#include <utility>
#include <vector>

namespace somkb::geometry {
namespace {

// A half-space n . p <= d bounding a box (n is an outward face normal).
struct HalfSpace {
  Eigen::Vector3d n;
  double d;
};

std::array<HalfSpace, 6> Faces(const OrientedBox& box) {
  std::array<HalfSpace, 6> out;
  const Eigen::Vector3d c = box.center();
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d axis = box.pose.linear().col(k);
    const double h = 0.5 * box.size[k];
    out[static_cast<size_t>(2 * k)] = {axis, axis.dot(c) + h};
    out[static_cast<size_t>(2 * k + 1)] = {-axis, -axis.dot(c) + h};
  }
  return out;
}

// The four corners of face `f` (as numbered by Faces()), counter-clockwise
// seen from outside, so that their area vector points along the face normal.
std::vector<Eigen::Vector3d> FacePolygon(const OrientedBox& box, int f) {
  const std::array<Eigen::Vector3d, 8> c = box.Corners();
  const int k = f / 2;
  const int bit = 1 << k;
  const int u = 1 << ((k + 1) % 3);
  const int v = 1 << ((k + 2) % 3);
  const int base = (f % 2 == 0) ? bit : 0;
  // (e_k, e_u, e_v) is right-handed, so u then v turns counter-clockwise about +e_k.
  std::vector<Eigen::Vector3d> poly = {
      c[static_cast<size_t>(base)], c[static_cast<size_t>(base | u)],
      c[static_cast<size_t>(base | u | v)], c[static_cast<size_t>(base | v)]};
  if (f % 2 == 1) std::swap(poly[1], poly[3]);
  return poly;
}

// Sutherland-Hodgman: the part of a convex polygon with n . p <= d.
std::vector<Eigen::Vector3d> Clip(const std::vector<Eigen::Vector3d>& poly, const HalfSpace& h) {
  std::vector<Eigen::Vector3d> out;
  out.reserve(poly.size() + 1);
  for (size_t i = 0; i < poly.size(); ++i) {
    const Eigen::Vector3d& p = poly[i];
    const Eigen::Vector3d& q = poly[(i + 1) % poly.size()];
    const double dp = h.n.dot(p) - h.d;
    const double dq = h.n.dot(q) - h.d;
    if (dp <= 0) out.push_back(p);
    if ((dp < 0 && dq > 0) || (dp > 0 && dq < 0)) out.push_back(p + (dp / (dp - dq)) * (q - p));
  }
  return out;
}

// (1/3) * p0 . (area vector): the polygon's share of the enclosed volume.
double VolumeShare(const std::vector<Eigen::Vector3d>& poly) {
  if (poly.size() < 3) return 0;
  Eigen::Vector3d area = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < poly.size(); ++i) area += poly[i].cross(poly[(i + 1) % poly.size()]);
  return poly[0].dot(area) / 6.0;
}

// Sum of the volume shares of `box`'s faces clipped by `other`. Faces lying
// in a plane of one of `skip_coplanar`'s faces with the same outward normal
// are left out: that piece of surface is counted once, from the other box.
double ClippedShares(const OrientedBox& box,
                     const OrientedBox& other,
                     const std::array<HalfSpace, 6>* skip_coplanar) {
  const std::array<HalfSpace, 6> mine = Faces(box);
  const std::array<HalfSpace, 6> clip = Faces(other);
  const double scale = 1.0 + box.size.maxCoeff() + box.center().norm();
  double sum = 0;
  for (int f = 0; f < 6; ++f) {
    if (skip_coplanar != nullptr) {
      bool coplanar = false;
      for (const HalfSpace& h : *skip_coplanar) {
        const HalfSpace& m = mine[static_cast<size_t>(f)];
        if (m.n.dot(h.n) > 1 - 1e-12 && std::abs(m.d - h.d) <= 1e-12 * scale) coplanar = true;
      }
      if (coplanar) continue;
    }
    std::vector<Eigen::Vector3d> poly = FacePolygon(box, f);
    for (const HalfSpace& h : clip) {
      poly = Clip(poly, h);
      if (poly.size() < 3) break;
    }
    sum += VolumeShare(poly);
  }
  return sum;
}

}  // namespace

OrientedBox OrientedBox::FromRowMajor(const std::array<double, 16>& m,
                                      const Eigen::Vector3d& size,
                                      bool has_size) {
  OrientedBox box;
  box.pose = geometry::FromRowMajor(m);
  box.size = size;
  box.has_size = has_size;
  return box;
}

OrientedBox OrientedBox::FromTranslationQuaternion(const Eigen::Vector3d& t,
                                                   const Eigen::Quaterniond& q,
                                                   const Eigen::Vector3d& size,
                                                   bool has_size) {
  OrientedBox box;
  box.pose = Eigen::Translation3d(t) * q.normalized();
  box.size = size;
  box.has_size = has_size;
  return box;
}

std::array<Eigen::Vector3d, 8> OrientedBox::Corners() const {
  std::array<Eigen::Vector3d, 8> out;
  const Eigen::Vector3d h = 0.5 * size;
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d local((i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(),
                                (i & 4) ? h.z() : -h.z());
    out[static_cast<size_t>(i)] = pose * local;
  }
  return out;
}

Eigen::AlignedBox3d OrientedBox::Bounds(Semantics semantics) const {
  const Eigen::Vector3d c = center();
  if (semantics == Semantics::kKnowRobAabb) {
    return Eigen::AlignedBox3d(c - 0.5 * size, c + 0.5 * size);
  }
  // |R| * half extents gives the half extents of the rotated box's bounds.
  const Eigen::Vector3d half = pose.linear().cwiseAbs() * (0.5 * size);
  return Eigen::AlignedBox3d(c - half, c + half);
}

bool OrientedBox::Contains(const Eigen::Vector3d& p, double margin) const {
  const Eigen::Vector3d local = pose.linear().transpose() * (p - center());
  return (local.cwiseAbs().array() <= (0.5 * size).array() + margin).all();
}

bool Overlap(const OrientedBox& a, const OrientedBox& b) {
  // Ericson, Real-Time Collision Detection 4.4.1, in a's frame. The epsilon
  // keeps near-parallel edge pairs (a cross axis near zero) from separating.
  constexpr double kEps = 1e-12;
  const Eigen::Matrix3d ra = a.pose.linear();
  const Eigen::Matrix3d r = ra.transpose() * b.pose.linear();
  const Eigen::Matrix3d abs_r = r.cwiseAbs().array() + kEps;
  const Eigen::Vector3d t = ra.transpose() * (b.center() - a.center());
  const Eigen::Vector3d ha = 0.5 * a.size;
  const Eigen::Vector3d hb = 0.5 * b.size;
  for (int i = 0; i < 3; ++i) {
    if (std::abs(t[i]) > ha[i] + hb.dot(abs_r.row(i))) return false;
  }
  for (int j = 0; j < 3; ++j) {
    if (std::abs(t.dot(r.col(j))) > ha.dot(abs_r.col(j)) + hb[j]) return false;
  }
  for (int i = 0; i < 3; ++i) {
    const int i1 = (i + 1) % 3;
    const int i2 = (i + 2) % 3;
    for (int j = 0; j < 3; ++j) {
      const int j1 = (j + 1) % 3;
      const int j2 = (j + 2) % 3;
      const double rad_a = ha[i1] * abs_r(i2, j) + ha[i2] * abs_r(i1, j);
      const double rad_b = hb[j1] * abs_r(i, j2) + hb[j2] * abs_r(i, j1);
      if (std::abs(t[i2] * r(i1, j) - t[i1] * r(i2, j)) > rad_a + rad_b) return false;
    }
  }
  return true;
}

namespace {

// The intersection of two boxes whose axes are parallel (b's rotation in a's
// frame a signed permutation): a product of interval overlaps, exact even
// when faces coincide, where clipping faces against each other is ill-posed
// (identical boxes, the usual case when a map is matched against itself).
std::optional<double> AlignedIntersectionVolume(const OrientedBox& a, const OrientedBox& b) {
  constexpr double kTol = 1e-9;
  const Eigen::Matrix3d r = a.pose.linear().transpose() * b.pose.linear();
  const Eigen::Matrix3d abs_r = r.cwiseAbs();
  for (int i = 0; i < 3; ++i) {
    if (std::abs(abs_r.row(i).maxCoeff() - 1.0) > kTol) return std::nullopt;
  }
  const Eigen::Vector3d t = a.pose.linear().transpose() * (b.center() - a.center());
  const Eigen::Vector3d ha = 0.5 * a.size;
  const Eigen::Vector3d hb = abs_r * (0.5 * b.size);
  double v = 1;
  for (int i = 0; i < 3; ++i) {
    const double lo = std::max(-ha[i], t[i] - hb[i]);
    const double hi = std::min(ha[i], t[i] + hb[i]);
    if (hi <= lo) return 0.0;
    v *= hi - lo;
  }
  return v;
}

}  // namespace

double IntersectionVolume(const OrientedBox& a, const OrientedBox& b) {
  if (a.Volume() <= 0 || b.Volume() <= 0 || !Overlap(a, b)) return 0;
  if (auto aligned = AlignedIntersectionVolume(a, b)) return *aligned;
  const std::array<HalfSpace, 6> a_faces = Faces(a);
  const double v = ClippedShares(a, b, nullptr) + ClippedShares(b, a, &a_faces);
  return std::max(0.0, std::min(v, std::min(a.Volume(), b.Volume())));
}

double IoU(const OrientedBox& a, const OrientedBox& b) {
  const double inter = IntersectionVolume(a, b);
  const double uni = a.Volume() + b.Volume() - inter;
  return uni > 0 ? inter / uni : 0;
}

}  // namespace somkb::geometry
