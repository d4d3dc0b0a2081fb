// SPDX-License-Identifier: BSD-3-Clause
//
// CAPE-style plane segmentation of an organised view (see planes.h): cell
// moments, PCA per cell, region growing over the cell grid, merging of
// adjacent coplanar regions, and pixel refinement along region borders.
#include "somkb/mapping/planes.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numeric>

namespace somkb::mapping {

void PointMoments::Add(const Eigen::Vector3d& p) {
  n += 1;
  sum += p;
  outer += p * p.transpose();
}

void PointMoments::Add(const PointMoments& o) {
  n += o.n;
  sum += o.sum;
  outer += o.outer;
}

Eigen::Matrix3d PointMoments::Covariance() const {
  if (n <= 0) return Eigen::Matrix3d::Zero();
  const Eigen::Vector3d m = Mean();
  return outer / n - m * m.transpose();
}

PointMoments PointMoments::Transformed(const Eigen::Isometry3d& T) const {
  const Eigen::Matrix3d R = T.linear();
  const Eigen::Vector3d t = T.translation();
  PointMoments o;
  o.n = n;
  o.sum = R * sum + n * t;
  const Eigen::Vector3d rs = R * sum;
  o.outer =
      R * outer * R.transpose() + rs * t.transpose() + t * rs.transpose() + n * t * t.transpose();
  return o;
}

PlaneFit FitPlane(const PointMoments& m) {
  PlaneFit f;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(m.Covariance());
  f.normal = es.eigenvectors().col(0);
  const Eigen::Vector3d ev = es.eigenvalues().cwiseMax(0.0);
  f.d = -f.normal.dot(m.Mean());
  f.mse = ev(0);
  f.curvature = ev.sum() > 0 ? ev(0) / ev.sum() : 0.0;
  return f;
}

Status PlaneSegmentOptions::Validate() const {
  auto bad = [](const char* f, const char* need) {
    return InvalidArgumentError(std::string("plane segmentation: ") + f + " must be " + need);
  };
  if (cell < 3 || cell > 64) return bad("cell", "3..64 pixels");
  if (!(min_valid_fraction > 0 && min_valid_fraction <= 1))
    return bad("min_valid_fraction", "in (0, 1]");
  if (!(sigma_coefficient >= 0) || !(sigma_floor > 0)) return bad("sigma_floor", "> 0");
  if (!(max_cell_sigmas > 0) || !(max_offset_sigmas > 0)) return bad("max_*_sigmas", "> 0");
  if (!(max_angle_deg > 0 && max_angle_deg < 90)) return bad("max_angle_deg", "in (0, 90)");
  if (min_cells < 1) return bad("min_cells", ">= 1");
  if (!(max_depth > 0)) return bad("max_depth", "> 0");
  return Status::Ok();
}

namespace {

struct Cell {
  PointMoments m;
  PlaneFit fit;
  double z = 0;  // mean depth
  bool planar = false;
};

// FitPlane with the closed-form 3x3 eigen solver: a cell's covariance is
// well conditioned enough in double, and it is several times faster than
// the iterative solver on the thousands of cells of a view.
PlaneFit FitPlaneDirect(const PointMoments& m) {
  PlaneFit f;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(m.Covariance());
  f.normal = es.eigenvectors().col(0);
  const Eigen::Vector3d ev = es.eigenvalues().cwiseMax(0.0);
  f.d = -f.normal.dot(m.Mean());
  f.mse = ev(0);
  f.curvature = ev.sum() > 0 ? ev(0) / ev.sum() : 0.0;
  return f;
}

int Find(std::vector<int>& parent, int i) {
  while (parent[i] != i) i = parent[i] = parent[parent[i]];
  return i;
}

}  // namespace

Result<PlaneSegmentation> SegmentPlanes(const View& view, const PlaneSegmentOptions& o) {
  SOMKB_RETURN_IF_ERROR(o.Validate());
  if (!view.organised()) {
    return InvalidArgumentError("plane segmentation: view " + view.info.depth_path +
                                " is not organised (width*height != points); pass an RGB-D frame "
                                "or an organised PCD");
  }
  const int W = view.width, H = view.height, C = o.cell;
  const int cw = W / C, ch = H / C;
  const auto sigma = [&](double z) { return o.sigma_coefficient * z * z + o.sigma_floor; };
  const double cos_max = std::cos(o.max_angle_deg * M_PI / 180.0);

  // 1. Cell moments and fits. The sums are scalar (six distinct products)
  // and the 3x3 eigen problems closed-form: this and step 4 are the
  // per-pixel work, the rest is per cell.
  std::vector<Cell> cells(static_cast<std::size_t>(cw) * ch);
  const int min_valid = static_cast<int>(std::ceil(o.min_valid_fraction * C * C));
  const float max_depth = static_cast<float>(o.max_depth);
  for (int cy = 0; cy < ch; ++cy) {
    for (int cx = 0; cx < cw; ++cx) {
      Cell& c = cells[cy * cw + cx];
      // Float sums of the points relative to the cell's first point (a few
      // cm: no cancellation), moved back to absolute moments in double.
      float n = 0, sx = 0, sy = 0, sz = 0, xx = 0, xy = 0, xz = 0, yy = 0, yz = 0, zz = 0;
      Eigen::Vector3f p0(0, 0, 0);
      bool have_p0 = false;
      for (int v = cy * C; v < (cy + 1) * C; ++v) {
        const Eigen::Vector3f* row = view.points.data() + static_cast<std::size_t>(v) * W;
        for (int u = cx * C; u < (cx + 1) * C; ++u) {
          const float fz = row[u].z();
          if (!(fz > 0 && fz < max_depth)) continue;  // also NaN
          if (!have_p0) {
            p0 = row[u];
            have_p0 = true;
          }
          const float x = row[u].x() - p0.x(), y = row[u].y() - p0.y(), z = fz - p0.z();
          n += 1;
          sx += x;
          sy += y;
          sz += z;
          xx += x * x;
          xy += x * y;
          xz += x * z;
          yy += y * y;
          yz += y * z;
          zz += z * z;
        }
      }
      if (n < min_valid) continue;
      const Eigen::Vector3d q(sx, sy, sz), o0 = p0.cast<double>();
      Eigen::Matrix3d qq;
      qq << xx, xy, xz, xy, yy, yz, xz, yz, zz;
      c.m.n = n;
      c.m.sum = q + n * o0;
      c.m.outer = qq + o0 * q.transpose() + q * o0.transpose() + n * o0 * o0.transpose();
      c.fit = FitPlaneDirect(c.m);
      c.z = c.m.Mean().z();
      if (c.fit.normal.dot(c.m.Mean()) > 0) {
        c.fit.normal = -c.fit.normal;
        c.fit.d = -c.fit.d;
      }
      const double sg = o.max_cell_sigmas * sigma(c.z);
      c.planar = c.fit.mse < sg * sg;
    }
  }

  // 2. Region growing from the flattest cells.
  std::vector<int> order;
  for (int i = 0; i < cw * ch; ++i)
    if (cells[i].planar) order.push_back(i);
  std::sort(order.begin(), order.end(),
            [&](int a, int b) { return cells[a].fit.mse < cells[b].fit.mse; });
  std::vector<int> region(cells.size(), -1);  // -1 free, -2 tried and dropped
  std::vector<PointMoments> rm;
  std::vector<PlaneFit> rf;
  std::vector<int> rcells;
  std::vector<int> queue;
  for (int seed : order) {
    if (region[seed] != -1) continue;
    const int r = static_cast<int>(rm.size());
    PointMoments m = cells[seed].m;
    PlaneFit fit = cells[seed].fit;
    double refit_at = 2;
    int count = 0;
    queue.assign(1, seed);
    region[seed] = r;
    std::vector<int> members;
    while (!queue.empty()) {
      const int c = queue.back();
      queue.pop_back();
      members.push_back(c);
      ++count;
      const int cx = c % cw, cy = c / cw;
      const int nb[4][2] = {{cx - 1, cy}, {cx + 1, cy}, {cx, cy - 1}, {cx, cy + 1}};
      for (const auto& q : nb) {
        if (q[0] < 0 || q[1] < 0 || q[0] >= cw || q[1] >= ch) continue;
        const int k = q[1] * cw + q[0];
        if (region[k] != -1 || !cells[k].planar) continue;
        if (cells[k].fit.normal.dot(fit.normal) < cos_max) continue;
        const double off = std::abs(fit.normal.dot(cells[k].m.Mean()) + fit.d);
        if (off > o.max_offset_sigmas * sigma(cells[k].z)) continue;
        region[k] = r;
        m.Add(cells[k].m);
        queue.push_back(k);
        if (m.n >= refit_at * cells[seed].m.n) {
          const Eigen::Vector3d old = fit.normal;
          fit = FitPlane(m);
          if (fit.normal.dot(old) < 0) {
            fit.normal = -fit.normal;
            fit.d = -fit.d;
          }
          refit_at *= 2;
        }
      }
    }
    if (count < o.min_cells) {
      for (int c : members) region[c] = -2;
      continue;
    }
    rm.push_back(m);
    rf.push_back(fit);
    rcells.push_back(count);
  }

  // 3. Merge adjacent regions that are one plane (growth order can split one).
  const int nr = static_cast<int>(rm.size());
  std::vector<int> parent(nr);
  std::iota(parent.begin(), parent.end(), 0);
  auto coplanar = [&](int a, int b) {
    if (rf[a].normal.dot(rf[b].normal) < cos_max) return false;
    const Eigen::Vector3d ma = rm[a].Mean(), mb = rm[b].Mean();
    return std::abs(rf[a].normal.dot(mb) + rf[a].d) < o.max_offset_sigmas * sigma(mb.z()) &&
           std::abs(rf[b].normal.dot(ma) + rf[b].d) < o.max_offset_sigmas * sigma(ma.z());
  };
  for (int cy = 0; cy < ch; ++cy) {
    for (int cx = 0; cx < cw; ++cx) {
      const int a = region[cy * cw + cx];
      if (a < 0) continue;
      for (const int k :
           {cx + 1 < cw ? cy * cw + cx + 1 : -1, cy + 1 < ch ? (cy + 1) * cw + cx : -1}) {
        if (k < 0 || region[k] < 0) continue;
        const int ra = Find(parent, a), rb = Find(parent, region[k]);
        if (ra != rb && coplanar(ra, rb)) {
          parent[rb] = ra;
          rm[ra].Add(rm[rb]);
          rcells[ra] += rcells[rb];
          const Eigen::Vector3d old = rf[ra].normal;
          rf[ra] = FitPlane(rm[ra]);
          if (rf[ra].normal.dot(old) < 0) {
            rf[ra].normal = -rf[ra].normal;
            rf[ra].d = -rf[ra].d;
          }
        }
      }
    }
  }
  std::vector<int> final_index(nr, -1);
  std::vector<int> roots;
  for (int r = 0; r < nr; ++r)
    if (Find(parent, r) == r) roots.push_back(r);
  std::sort(roots.begin(), roots.end(), [&](int a, int b) { return rm[a].n > rm[b].n; });
  PlaneSegmentation out;
  out.width = W;
  out.height = H;
  for (int r : roots) {
    final_index[r] = static_cast<int>(out.planes.size());
    ViewPlane p;
    p.fit = rf[r];
    p.cells = rcells[r];
    out.planes.push_back(p);
  }
  std::vector<int> cell_plane(cells.size(), -1);
  for (std::size_t c = 0; c < cells.size(); ++c)
    if (region[c] >= 0) cell_plane[c] = final_index[Find(parent, region[c])];

  // 4. Pixels: a planar cell's pixels on its plane, and the pixels of the
  // other cells on the plane of a neighbouring cell (region borders, edges).
  // Moments are summed per plane in scalars and stored once at the end.
  out.labels.assign(static_cast<std::size_t>(W) * H, -1);
  struct Sums {
    double n = 0, sx = 0, sy = 0, sz = 0, xx = 0, xy = 0, xz = 0, yy = 0, yz = 0, zz = 0;
  };
  std::vector<Sums> sums(out.planes.size());
  const double tol_a = o.max_offset_sigmas * o.sigma_coefficient;
  const double tol_b = o.max_offset_sigmas * o.sigma_floor;
  for (int cy = 0; cy < ch; ++cy) {
    for (int cx = 0; cx < cw; ++cx) {
      const int own = cell_plane[cy * cw + cx];
      int cand[9];
      int nc = 0;
      if (own >= 0) {
        cand[nc++] = own;
      } else {
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const int x = cx + dx, y = cy + dy;
            if (x < 0 || y < 0 || x >= cw || y >= ch) continue;
            const int p = cell_plane[y * cw + x];
            if (p >= 0 && std::find(cand, cand + nc, p) == cand + nc) cand[nc++] = p;
          }
      }
      if (nc == 0) continue;
      double pn[9][4];
      for (int k = 0; k < nc; ++k) {
        const PlaneFit& f = out.planes[cand[k]].fit;
        pn[k][0] = f.normal.x();
        pn[k][1] = f.normal.y();
        pn[k][2] = f.normal.z();
        pn[k][3] = f.d;
      }
      for (int v = cy * C; v < (cy + 1) * C; ++v) {
        const std::size_t row = static_cast<std::size_t>(v) * W;
        for (int u = cx * C; u < (cx + 1) * C; ++u) {
          const std::size_t i = row + u;
          const Eigen::Vector3f& pf = view.points[i];
          const float fz = pf.z();
          if (!(fz > 0 && fz < max_depth)) continue;
          const double x = pf.x(), y = pf.y(), z = fz;
          double best_d = tol_a * z * z + tol_b;
          int best = -1;
          for (int k = 0; k < nc; ++k) {
            const double dist = std::abs(pn[k][0] * x + pn[k][1] * y + pn[k][2] * z + pn[k][3]);
            if (dist < best_d) {
              best_d = dist;
              best = k;
            }
          }
          if (best < 0) continue;
          const int pl = cand[best];
          out.labels[i] = pl;
          Sums& s = sums[pl];
          s.n += 1;
          s.sx += x;
          s.sy += y;
          s.sz += z;
          s.xx += x * x;
          s.xy += x * y;
          s.xz += x * z;
          s.yy += y * y;
          s.yz += y * z;
          s.zz += z * z;
        }
      }
    }
  }
  for (std::size_t k = 0; k < out.planes.size(); ++k) {
    const Sums& s = sums[k];
    PointMoments& m = out.planes[k].moments;
    m.n = s.n;
    m.sum = Eigen::Vector3d(s.sx, s.sy, s.sz);
    m.outer << s.xx, s.xy, s.xz, s.xy, s.yy, s.yz, s.xz, s.yz, s.zz;
    out.planes[k].pixels = static_cast<int>(s.n);
  }
  for (ViewPlane& p : out.planes) {
    if (p.moments.n < 3) continue;
    const Eigen::Vector3d old = p.fit.normal;
    p.fit = FitPlane(p.moments);
    if (p.fit.normal.dot(old) < 0) {
      p.fit.normal = -p.fit.normal;
      p.fit.d = -p.fit.d;
    }
  }
  return out;
}

}  // namespace somkb::mapping
