// SPDX-License-Identifier: BSD-3-Clause
//
// The plane segmentation as it was before it was made faster (per-pixel
// Eigen moments, the iterative eigen solver per cell): the tests check
// that SegmentPlanes still gives the same planes and labels.
#include "mapping/planes_reference.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numeric>

namespace somkb::mapping::test_support {

namespace {

struct Cell {
  PointMoments m;
  PlaneFit fit;
  double z = 0;  // mean depth
  bool planar = false;
};

int Find(std::vector<int>& parent, int i) {
  while (parent[i] != i) i = parent[i] = parent[parent[i]];
  return i;
}

}  // namespace

Result<PlaneSegmentation> SegmentPlanesReference(const View& view, const PlaneSegmentOptions& o) {
  SOMKB_RETURN_IF_ERROR(o.Validate());
  if (!view.organised()) {
    return InvalidArgumentError("plane segmentation: view " + view.info.depth_path +
                                " is not organised (width*height != points); pass an RGB-D frame "
                                "or an organised PCD");
  }
  const int W = view.width, H = view.height, C = o.cell;
  const int cw = W / C, ch = H / C;
  const auto sigma = [&](double z) { return o.sigma_coefficient * z * z + o.sigma_floor; };
  const auto valid = [&](const Eigen::Vector3f& p) {
    return std::isfinite(p.z()) && p.z() > 0 && p.z() < o.max_depth;
  };
  const double cos_max = std::cos(o.max_angle_deg * M_PI / 180.0);

  // 1. Cell moments and fits.
  std::vector<Cell> cells(static_cast<std::size_t>(cw) * ch);
  const int min_valid = static_cast<int>(std::ceil(o.min_valid_fraction * C * C));
  for (int cy = 0; cy < ch; ++cy) {
    for (int cx = 0; cx < cw; ++cx) {
      Cell& c = cells[cy * cw + cx];
      for (int v = cy * C; v < (cy + 1) * C; ++v) {
        const Eigen::Vector3f* row = view.points.data() + static_cast<std::size_t>(v) * W;
        for (int u = cx * C; u < (cx + 1) * C; ++u)
          if (valid(row[u])) c.m.Add(row[u].cast<double>());
      }
      if (c.m.n < min_valid) continue;
      c.fit = FitPlane(c.m);
      c.z = c.m.Mean().z();
      if (c.fit.normal.dot(c.m.Mean()) > 0) {
        c.fit.normal = -c.fit.normal;
        c.fit.d = -c.fit.d;
      }
      const double s = o.max_cell_sigmas * sigma(c.z);
      c.planar = c.fit.mse < s * s;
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
  out.labels.assign(static_cast<std::size_t>(W) * H, -1);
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
      for (int v = cy * C; v < (cy + 1) * C; ++v) {
        for (int u = cx * C; u < (cx + 1) * C; ++u) {
          const std::size_t i = static_cast<std::size_t>(v) * W + u;
          const Eigen::Vector3f& pf = view.points[i];
          if (!valid(pf)) continue;
          const Eigen::Vector3d p = pf.cast<double>();
          const double tol = o.max_offset_sigmas * sigma(p.z());
          int best = -1;
          double best_d = tol;
          for (int k = 0; k < nc; ++k) {
            const PlaneFit& f = out.planes[cand[k]].fit;
            const double dist = std::abs(f.normal.dot(p) + f.d);
            if (dist < best_d) {
              best_d = dist;
              best = cand[k];
            }
          }
          if (best < 0) continue;
          out.labels[i] = best;
          out.planes[best].moments.Add(p);
          ++out.planes[best].pixels;
        }
      }
    }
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

}  // namespace somkb::mapping::test_support
