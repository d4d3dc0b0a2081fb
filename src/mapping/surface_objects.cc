// SPDX-License-Identifier: BSD-3-Clause
//
// Objects on support surfaces (see surface_objects.h).
#include "somkb/mapping/surface_objects.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <unordered_map>

#include "interpret_internal.h"
#include "somkb/mapping/interpret.h"

namespace somkb::mapping {

const char* SurfaceObjectClassName(SurfaceObjectClass c) {
  switch (c) {
    case SurfaceObjectClass::kCup:
      return "Cup";
    case SurfaceObjectClass::kBottle:
      return "Bottle";
    case SurfaceObjectClass::kDinnerPlate:
      return "DinnerPlate";
    case SurfaceObjectClass::kOther:
      return "HumanScaleObject";
  }
  return "HumanScaleObject";
}

Status SurfaceObjectOptions::Validate() const {
  auto bad = [](const char* f, const char* need) {
    return InvalidArgumentError(std::string("surface objects: ") + f + " must be " + need);
  };
  if (!(min_height > 0 && max_height > min_height))
    return bad("min_height/max_height", "0 < min < max (m)");
  if (!(hull_margin >= 0)) return bad("hull_margin", ">= 0 m");
  if (!(wall_clearance >= 0)) return bad("wall_clearance", ">= 0 m");
  if (!(voxel >= 0.002 && voxel <= 0.05)) return bad("voxel", "in [0.002, 0.05] m");
  if (min_voxel_points < 1) return bad("min_voxel_points", ">= 1");
  if (min_cluster_voxels < 1) return bad("min_cluster_voxels", ">= 1");
  if (min_views < 1) return bad("min_views", ">= 1");
  if (!(min_footprint >= 0)) return bad("min_footprint", ">= 0 m");
  if (pixel_stride < 1 || pixel_stride > 16) return bad("pixel_stride", "1..16");
  if (!(max_support_area >= 0)) return bad("max_support_area", ">= 0 m^2");
  return Status::Ok();
}

namespace {

// A support plane ready for point tests.
struct Support {
  int plane = -1;
  Eigen::Isometry3d T_plane_world;
  std::vector<Eigen::Vector2d> hull;  // plane frame, counter-clockwise
};

// A plane whose points are not objects (walls, fronts, large vertical sides).
struct Blocker {
  Eigen::Vector3d normal;
  double d;
  Eigen::Isometry3d T_plane_world;
  Eigen::Vector2d min, max;
};

struct Voxel {
  int points = 0;
  int support = -1;  // index into the supports
  Eigen::Vector3f sum = Eigen::Vector3f::Zero();
  std::vector<int> views;  // ascending: views are visited in order
};

constexpr int kBias = 1 << 20;
std::uint64_t Key(int x, int y, int z) {
  return (static_cast<std::uint64_t>(x + kBias) << 42) |
         (static_cast<std::uint64_t>(y + kBias) << 21) | static_cast<std::uint64_t>(z + kBias);
}
int KeyPart(std::uint64_t k, int shift) {
  return static_cast<int>((k >> shift) & ((1u << 21) - 1)) - kBias;
}

// Signed distance inside a counter-clockwise convex polygon (negative outside).
double InsideBy(const std::vector<Eigen::Vector2d>& hull, const Eigen::Vector2d& p) {
  if (hull.size() < 3) return -1.0;
  double inside = 1e9;
  for (std::size_t i = 0; i < hull.size(); ++i) {
    const Eigen::Vector2d& a = hull[i];
    const Eigen::Vector2d& b = hull[(i + 1) % hull.size()];
    const Eigen::Vector2d e = b - a;
    const double len = e.norm();
    if (len <= 0) continue;
    inside = std::min(inside, (e.x() * (p - a).y() - e.y() * (p - a).x()) / len);
  }
  return inside;
}

// Circle through the footprint's hull vertices: a view of a cylinder shows
// an arc whose hull vertices lie on the circle, and so does a visible top,
// so the centre is not pulled toward the cameras as the points' mean is.
bool FitCircle(const std::vector<Eigen::Vector2d>& pts,
               Eigen::Vector2d* centre,
               double* radius,
               double* rms) {
  if (pts.size() < 5) return false;
  // Kasa's algebraic fit: x^2 + y^2 + D x + E y + F = 0, centred for conditioning.
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : pts) mean += p;
  mean /= static_cast<double>(pts.size());
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  for (const auto& q : pts) {
    const Eigen::Vector2d p = q - mean;
    const Eigen::Vector3d row(p.x(), p.y(), 1.0);
    A += row * row.transpose();
    b += row * -(p.squaredNorm());
  }
  const Eigen::Vector3d s = A.ldlt().solve(b);
  Eigen::Vector2d c(-s(0) / 2, -s(1) / 2);
  double r2 = c.squaredNorm() - s(2);
  if (!(r2 > 0) || !s.allFinite()) return false;
  double r = std::sqrt(r2);
  // Gauss-Newton on the geometric distances.
  for (int it = 0; it < 10; ++it) {
    Eigen::Matrix3d JtJ = Eigen::Matrix3d::Zero();
    Eigen::Vector3d Jtr = Eigen::Vector3d::Zero();
    for (const auto& q : pts) {
      const Eigen::Vector2d d = (q - mean) - c;
      const double n = std::max(d.norm(), 1e-9);
      const Eigen::Vector3d J(-d.x() / n, -d.y() / n, -1.0);
      const double res = n - r;
      JtJ += J * J.transpose();
      Jtr += J * res;
    }
    const Eigen::Vector3d step = JtJ.ldlt().solve(-Jtr);
    if (!step.allFinite()) return false;
    c += step.head<2>();
    r += step(2);
    if (step.norm() < 1e-6) break;
  }
  double ss = 0;
  for (const auto& q : pts) {
    const double res = ((q - mean) - c).norm() - r;
    ss += res * res;
  }
  *centre = c + mean;
  *radius = r;
  *rms = std::sqrt(ss / pts.size());
  return r > 0 && std::isfinite(r);
}

// Score in [0, 1] of x within [lo, hi]: 1 at the centre, 0 at the ends.
double Within(double x, double lo, double hi) {
  if (x < lo || x > hi) return -1.0;
  const double mid = (lo + hi) / 2, half = (hi - lo) / 2;
  return 1.0 - std::abs(x - mid) / half;
}

}  // namespace

Result<std::vector<SurfaceObject>> FindSurfaceObjects(const std::vector<PosedView>& views,
                                                      SemanticMap& map,
                                                      const SurfaceObjectOptions& o) {
  SOMKB_RETURN_IF_ERROR(o.Validate());
  const Eigen::Vector3d up = map.up.normalized();

  // A small support standing on a larger one is the top of an object on it
  // (a plate's top is a horizontal plane 2 cm above the counter).
  for (std::size_t s = 0; s < map.planes.size(); ++s) {
    MapPlane& small = map.planes[s];
    if (small.klass != PlaneClass::kSupport || small.area >= o.max_support_area) continue;
    for (std::size_t t = 0; t < map.planes.size(); ++t) {
      const MapPlane& big = map.planes[t];
      if (t == s || big.klass != PlaneClass::kSupport || big.area <= small.area) continue;
      const Eigen::Vector3d l = big.T_world_plane.inverse() * small.moments.Mean();
      if (l.z() > 0.005 && l.z() <= o.max_height && InsideBy(big.hull, l.head<2>()) > 0) {
        small.klass = PlaneClass::kOther;
        break;
      }
    }
  }
  std::vector<Support> supports;
  std::vector<Blocker> blockers;
  for (std::size_t i = 0; i < map.planes.size(); ++i) {
    const MapPlane& m = map.planes[i];
    if (m.klass == PlaneClass::kSupport && m.hull.size() >= 3) {
      supports.push_back({static_cast<int>(i), m.T_world_plane.inverse(), m.hull});
    } else if ((m.klass == PlaneClass::kWall || m.klass == PlaneClass::kFront || m.area > 0.25) &&
               std::abs(m.fit.normal.dot(up)) < 0.9) {
      blockers.push_back({m.fit.normal, m.fit.d, m.T_world_plane.inverse(), m.min, m.max});
    }
  }
  std::vector<SurfaceObject> out;
  if (supports.empty()) return out;
  // Heights (along up) where an object point may be: a quick first test.
  double band_lo = 1e9, band_hi = -1e9;
  for (const Support& s : supports) {
    const Eigen::Vector3d origin = s.T_plane_world.inverse().translation();
    band_lo = std::min(band_lo, up.dot(origin) + o.min_height * 0.5);
    band_hi = std::max(band_hi, up.dot(origin) + o.max_height + 0.05);
  }

  // 1. Points above a support, inside its hull, off the walls: into voxels.
  std::unordered_map<std::uint64_t, Voxel> voxels;
  const double inv = 1.0 / o.voxel;
  for (std::size_t vi = 0; vi < views.size(); ++vi) {
    const View& v = views[vi].view;
    const Eigen::Matrix3d R = views[vi].T_world_camera.linear();
    const Eigen::Vector3d t = views[vi].T_world_camera.translation();
    const Eigen::Vector3d up_cam = R.transpose() * up;
    const double up_t = up.dot(t);
    for (int y = 0; y < v.height; y += o.pixel_stride) {
      const Eigen::Vector3f* row = v.points.data() + static_cast<std::size_t>(y) * v.width;
      for (int x = 0; x < v.width; x += o.pixel_stride) {
        const Eigen::Vector3f& pf = row[x];
        if (!(pf.z() > 0) || !std::isfinite(pf.z())) continue;
        const Eigen::Vector3d pc = pf.cast<double>();
        const double h = up_cam.dot(pc) + up_t;
        if (h < band_lo || h > band_hi) continue;
        const Eigen::Vector3d p = R * pc + t;
        int best = -1;
        double best_h = 1e9;
        for (std::size_t s = 0; s < supports.size(); ++s) {
          const Eigen::Vector3d l = supports[s].T_plane_world * p;
          if (l.z() < o.min_height || l.z() > o.max_height || l.z() >= best_h) continue;
          if (InsideBy(supports[s].hull, l.head<2>()) < o.hull_margin) continue;
          best = static_cast<int>(s);
          best_h = l.z();
        }
        if (best < 0) continue;
        bool blocked = false;
        for (const Blocker& b : blockers) {
          if (std::abs(b.normal.dot(p) + b.d) > o.wall_clearance) continue;
          const Eigen::Vector3d l = b.T_plane_world * p;
          if (l.x() >= b.min.x() - 0.05 && l.x() <= b.max.x() + 0.05 && l.y() >= b.min.y() - 0.05 &&
              l.y() <= b.max.y() + 0.05) {
            blocked = true;
            break;
          }
        }
        if (blocked) continue;
        Voxel& vox = voxels[Key(static_cast<int>(std::floor(p.x() * inv)),
                                static_cast<int>(std::floor(p.y() * inv)),
                                static_cast<int>(std::floor(p.z() * inv)))];
        ++vox.points;
        vox.sum += p.cast<float>();
        vox.support = best;
        if (vox.views.empty() || vox.views.back() != static_cast<int>(vi))
          vox.views.push_back(static_cast<int>(vi));
      }
    }
  }

  // 2. Clusters: connected occupied voxels (26-neighbourhood), visited in
  // key order so that the result does not depend on the hash table.
  std::vector<std::uint64_t> keys;
  for (const auto& [k, vox] : voxels)
    if (vox.points >= o.min_voxel_points) keys.push_back(k);
  std::sort(keys.begin(), keys.end());
  std::unordered_map<std::uint64_t, int> cluster_of;
  cluster_of.reserve(keys.size());
  for (std::uint64_t k : keys) cluster_of[k] = -1;
  const int need_views = std::min<int>(o.min_views, static_cast<int>(views.size()));
  int next_cluster = 0;
  std::vector<std::uint64_t> members, queue;
  for (std::uint64_t seed : keys) {
    if (cluster_of[seed] != -1) continue;
    const int id = next_cluster++;
    members.clear();
    queue.assign(1, seed);
    cluster_of[seed] = id;
    while (!queue.empty()) {
      const std::uint64_t k = queue.back();
      queue.pop_back();
      members.push_back(k);
      const int x = KeyPart(k, 42), y = KeyPart(k, 21), z = KeyPart(k, 0);
      for (int dz = -1; dz <= 1; ++dz)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            auto it = cluster_of.find(Key(x + dx, y + dy, z + dz));
            if (it == cluster_of.end() || it->second != -1) continue;
            it->second = id;
            queue.push_back(it->first);
          }
    }
    if (static_cast<int>(members.size()) < o.min_cluster_voxels) continue;

    // 3. The cluster's support (most voxels), views, footprint and height.
    std::vector<int> votes(supports.size(), 0);
    std::vector<int> seen;
    for (std::uint64_t k : members) {
      const Voxel& vox = voxels[k];
      ++votes[vox.support];
      seen.insert(seen.end(), vox.views.begin(), vox.views.end());
    }
    std::sort(seen.begin(), seen.end());
    seen.erase(std::unique(seen.begin(), seen.end()), seen.end());
    if (static_cast<int>(seen.size()) < need_views) continue;
    const int si = static_cast<int>(std::max_element(votes.begin(), votes.end()) - votes.begin());
    const Support& sup = supports[si];
    std::vector<Eigen::Vector2d> foot;
    std::vector<double> heights;
    foot.reserve(members.size());
    for (std::uint64_t k : members) {
      const Voxel& vox = voxels[k];
      const Eigen::Vector3d l = sup.T_plane_world * (vox.sum / vox.points).cast<double>();
      foot.push_back(l.head<2>());
      heights.push_back(l.z());
    }
    const double top = *std::max_element(heights.begin(), heights.end()) + 0.5 * o.voxel;
    // Principal axes of the footprint.
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (const auto& f : foot) mean += f;
    mean /= static_cast<double>(foot.size());
    Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
    for (const auto& f : foot) cov += (f - mean) * (f - mean).transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(cov);
    Eigen::Vector2d ax = es.eigenvectors().col(1).normalized();
    if (ax.x() < 0 || (ax.x() == 0 && ax.y() < 0)) ax = -ax;
    const Eigen::Vector2d ay(-ax.y(), ax.x());
    Eigen::Vector2d lo(1e9, 1e9), hi(-1e9, -1e9);
    for (const auto& f : foot) {
      const Eigen::Vector2d q(ax.dot(f), ay.dot(f));
      lo = lo.cwiseMin(q);
      hi = hi.cwiseMax(q);
    }
    Eigen::Vector2d extent = (hi - lo).array() + o.voxel;
    // A real Kinect's vertical surfaces (stair risers, shelf sides, the
    // edges of planes) leave sheets one voxel thin above a support.
    if (extent.minCoeff() < o.min_footprint) continue;
    Eigen::Vector2d centre = ax * (lo.x() + hi.x()) / 2 + ay * (lo.y() + hi.y()) / 2;
    SurfaceObject obj;
    // A round footprint: centre and diameter from the circle through its hull.
    Eigen::Vector2d cc;
    double r = 0, rms = 0;
    const std::vector<Eigen::Vector2d> hull = internal::ConvexHull2d(foot);
    if (FitCircle(hull, &cc, &r, &rms) && r > 0.015 && r < 0.2 && rms < 0.15 * r + 0.5 * o.voxel &&
        r < 0.75 * extent.maxCoeff() && (cc - centre).norm() < 0.5 * extent.maxCoeff()) {
      obj.round = true;
      centre = cc;
      const double dia = 2 * r + 0.5 * o.voxel;
      extent = Eigen::Vector2d(dia, dia);
    }

    // 4. Class from size and shape.
    const double dia = extent.maxCoeff();
    const double aspect = extent.minCoeff() / std::max(dia, 1e-6);
    double narrow_top = 1.0;  // width of the top quarter over the full width (a bottle's neck)
    {
      Eigen::Vector2d tlo(1e9, 1e9), thi(-1e9, -1e9);
      int n = 0;
      for (std::size_t i = 0; i < foot.size(); ++i) {
        if (heights[i] < 0.75 * top) continue;
        const Eigen::Vector2d q(ax.dot(foot[i]), ay.dot(foot[i]));
        tlo = tlo.cwiseMin(q);
        thi = thi.cwiseMax(q);
        ++n;
      }
      if (n > 0) narrow_top = ((thi - tlo).maxCoeff() + o.voxel) / std::max(dia, 1e-6);
    }
    struct Candidate {
      SurfaceObjectClass klass;
      double score;
    };
    const Candidate cands[] = {
        {SurfaceObjectClass::kDinnerPlate,
         std::min(Within(top, 0.008, 0.05), Within(dia, 0.12, 0.34))},
        {SurfaceObjectClass::kCup, std::min(Within(top, 0.05, 0.16), Within(dia, 0.05, 0.13))},
        {SurfaceObjectClass::kBottle, std::min(Within(top, 0.15, 0.40), Within(dia, 0.035, 0.13)) +
                                          (narrow_top < 0.7 ? 0.3 : -0.2)},
    };
    obj.klass = SurfaceObjectClass::kOther;
    double best = 0;
    for (const Candidate& c : cands) {
      if (c.score >= 0 && (obj.klass == SurfaceObjectClass::kOther || c.score > best)) {
        obj.klass = c.klass;
        best = c.score;
      }
    }
    // Cups, bottles and plates are round: a long or unround footprint is less likely one.
    const double shape = (obj.round ? 1.0 : 0.75) * (aspect > 0.7 ? 1.0 : 0.7);
    obj.confidence = obj.klass == SurfaceObjectClass::kOther
                         ? 0.5
                         : std::clamp((0.55 + 0.4 * std::min(best, 1.0)) * shape, 0.05, 0.99);
    obj.support = sup.plane;
    const Eigen::Isometry3d T_world_plane = sup.T_plane_world.inverse();
    Eigen::Matrix3d Rb;
    Rb.col(0) = T_world_plane.linear() * Eigen::Vector3d(ax.x(), ax.y(), 0);
    Rb.col(2) = T_world_plane.linear().col(2);
    Rb.col(1) = Rb.col(2).cross(Rb.col(0));
    obj.T_world_box.linear() = Rb;
    obj.T_world_box.translation() =
        T_world_plane * Eigen::Vector3d(centre.x(), centre.y(), top / 2);
    obj.size = Eigen::Vector3d(extent.x(), extent.y(), top);
    obj.voxels = static_cast<int>(members.size());
    obj.views = std::move(seen);
    out.push_back(std::move(obj));
  }
  return out;
}

}  // namespace somkb::mapping
