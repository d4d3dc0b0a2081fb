// SPDX-License-Identifier: BSD-3-Clause
//
// Fronts, handles and cabinets (see interpret.h). Every front plane gets a
// fine raster in its own frame into which every view votes, pixel by pixel:
// points on the plane, points proud of it (handles), rays that pass through
// it to something behind (the gaps between fronts) and rays without depth
// that cross it (holes: specular handles). Fronts are the connected surface
// cut along gap lines; handles are clusters of proud cells, or of hole cells
// whose colour stands out from the front's (median/MAD).
#include <algorithm>
#include <atomic>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <string>
#include <thread>

#include "interpret_internal.h"

namespace somkb::mapping::internal {
namespace {

// Assumed distance of a specular handle's bar from its front (no depth is seen).
constexpr double kSpecularStandoff = 0.023;
constexpr double kSpecularCentre = 0.015;  // and of the centre of its box

struct Raster {
  int nx = 0, ny = 0;
  double cell = 0;
  Eigen::Vector2d origin;  // plane coordinates of cell (0, 0)'s corner
  std::vector<float> on, through, proud, hole, proud_max, on_gray, hole_gray;
  std::vector<float> hole_sx,
      hole_sy;  // sums of hole rays' in-plane slope (x, y per unit of depth)
  std::size_t Index(int x, int y) const { return static_cast<std::size_t>(y) * nx + x; }
  bool Cell(const Eigen::Vector2d& p, int& x, int& y) const {
    x = static_cast<int>(std::floor((p.x() - origin.x()) / cell));
    y = static_cast<int>(std::floor((p.y() - origin.y()) / cell));
    return x >= 0 && y >= 0 && x < nx && y < ny;
  }
  Eigen::Vector2d Centre(double x, double y) const {
    return origin + Eigen::Vector2d((x + 0.5) * cell, (y + 0.5) * cell);
  }
};

float Gray(const View& v, std::size_t i) {
  if (!v.gray.empty()) return v.gray[i];
  if (!v.colors.empty())
    return 0.299f * v.colors[i][0] + 0.587f * v.colors[i][1] + 0.114f * v.colors[i][2];
  return 0.f;
}

// A view's registration correction on one front plane: an in-plane shift
// and the plane as that view sees it, s = a + b x + c y (m) from the map's.
struct ViewFix {
  Eigen::Vector2d shift = Eigen::Vector2d::Zero();
  Eigen::Vector3d tilt = Eigen::Vector3d::Zero();  // a, b, c
  double Offset(const Eigen::Vector3d& q) const {
    return tilt.x() + tilt.y() * q.x() + tilt.z() * q.y();
  }
};

// What a pixel of a view says about a front plane.
enum class Ray { kOn, kProud, kThrough, kHole };

// Rows [r0, r1) and columns [c0, c1) of a view's image.
struct PixelWindow {
  int r0 = 0, r1 = 0, c0 = 0, c1 = 0;
};

// The pixels of a view whose point or ray can fall in the plane's rectangle
// [lo, hi] (plane frame) widened by `margin`, between z_lo and z_hi off the
// plane: the bounding box of that slab's image (a front seen by a view
// covers a part of its image only, and most views of a capture do not see
// a given front at all). The whole image when the slab reaches behind the
// camera, where the box of its corners' images would not hold it.
PixelWindow WindowOf(const PosedView& pv,
                     const MapPlane& plane,
                     const Eigen::Vector2d& lo,
                     const Eigen::Vector2d& hi,
                     double margin,
                     double z_lo,
                     double z_hi) {
  const View& v = pv.view;
  const PixelWindow full{0, v.height, 0, v.width};
  const Eigen::Isometry3d to_cam = pv.T_world_camera.inverse() * plane.T_world_plane;
  const CameraIntrinsics& K = pv.intrinsics;
  double u0 = 1e18, u1 = -1e18, w0 = 1e18, w1 = -1e18;
  for (double x : {lo.x() - margin, hi.x() + margin})
    for (double y : {lo.y() - margin, hi.y() + margin})
      for (double z : {z_lo, z_hi}) {
        const Eigen::Vector3d p = to_cam * Eigen::Vector3d(x, y, z);
        if (!(p.z() > 0.02)) return full;
        const double u = K.fx * p.x() / p.z() + K.cx, w = K.fy * p.y() / p.z() + K.cy;
        u0 = std::min(u0, u);
        u1 = std::max(u1, u);
        w0 = std::min(w0, w);
        w1 = std::max(w1, w);
      }
  auto clip = [](double a, int n) {
    return static_cast<int>(std::clamp(a, 0.0, static_cast<double>(n)));
  };
  return {clip(std::floor(w0) - 1, v.height), clip(std::ceil(w1) + 2, v.height),
          clip(std::floor(u0) - 1, v.width), clip(std::ceil(u1) + 2, v.width)};
}

// The first multiple of `stride` at or after `a`: windows keep the grid of a full pass.
int OnGrid(int a, int stride) { return (a + stride - 1) / stride * stride; }

// Visits the pixels of a view that say something about `plane` inside its
// rectangle [lo, hi] (plane frame; others may be visited too): f(kind, q,
// s, i, dl) with q the in-plane position and s the signed distance of the
// point from the plane (0 for holes), both corrected by the view's `fix`, i
// the pixel and dl the ray direction in the plane's frame.
template <class F>
void Visit(const PosedView& pv,
           const MapPlane& plane,
           const InterpretOptions& o,
           const ViewFix& fix,
           int stride,
           const Eigen::Vector2d& lo,
           const Eigen::Vector2d& hi,
           F&& f) {
  const View& v = pv.view;
  const Eigen::Isometry3d& T = pv.T_world_camera;
  const Eigen::Vector3d n = plane.fit.normal;
  const double d = plane.fit.d;
  const Eigen::Vector3d C = T.translation();
  const double sc = n.dot(C) + d;
  if (sc < 0.2) return;  // the camera is behind the front or grazing it
  const Eigen::Isometry3d to_plane = plane.T_world_plane.inverse();
  const Eigen::Matrix3d R = T.linear();
  const CameraIntrinsics& K = pv.intrinsics;
  const double coef = o.segment.sigma_coefficient;
  // The slab a kept pixel's point (or crossing) lies in: the view's own
  // plane (its fix, extreme at the corners) from the deepest on-plane
  // tolerance (a Kinect's noise at 10 m) behind to the farthest proud point
  // in front; widened by the largest shift a view gets.
  double off_lo = 0, off_hi = 0;
  for (double x : {lo.x(), hi.x()})
    for (double y : {lo.y(), hi.y()}) {
      off_lo = std::min(off_lo, fix.Offset({x, y, 0}));
      off_hi = std::max(off_hi, fix.Offset({x, y, 0}));
    }
  const double deepest = 1.5 * (coef * 100.0 + 0.001) + 0.01;
  const double farthest = std::max(o.handle_max_proud, 2.5 * (coef * 100.0 + 0.001)) + 0.01;
  const double shift = fix.shift.cwiseAbs().maxCoeff() + 0.01;
  const PixelWindow win = WindowOf(pv, plane, lo, hi, shift, off_lo - deepest, off_hi + farthest);
  for (int row = OnGrid(win.r0, stride); row < win.r1; row += stride) {
    for (int col = OnGrid(win.c0, stride); col < win.c1; col += stride) {
      const std::size_t i = static_cast<std::size_t>(row) * v.width + col;
      const Eigen::Vector3f& pc = v.points[i];
      if (!std::isfinite(pc.z()) || pc.z() <= 0) {
        const Eigen::Vector3d dir =
            R * Eigen::Vector3d((col - K.cx) / K.fx, (row - K.cy) / K.fy, 1.0);
        const double den = n.dot(dir);
        if (den >= -1e-6) continue;
        const Eigen::Vector3d q0 = to_plane * (C + (-sc / den) * dir);
        const double lambda = -(sc - fix.Offset(q0)) / den;
        if (lambda > 5.0 || lambda <= 0) continue;
        const Eigen::Vector3d q = to_plane * (C + lambda * dir);
        f(Ray::kHole, Eigen::Vector2d(q.head<2>() + fix.shift), 0.0, i,
          Eigen::Vector3d(to_plane.linear() * dir));
        continue;
      }
      const Eigen::Vector3d pw = T * pc.cast<double>();
      const double raw = n.dot(pw) + d;
      const Eigen::Vector3d qp = to_plane * pw;
      const double corr = fix.Offset(qp);
      const double s = raw - corr;
      const double z = pc.z();
      const double sz = coef * z * z + 0.001;
      const double tol = std::max(0.006, 2.5 * sz);
      if (s <= tol && s >= -std::max(0.005, 1.5 * sz)) {
        f(Ray::kOn, Eigen::Vector2d(qp.head<2>() + fix.shift), s, i, Eigen::Vector3d::Zero());
      } else if (s > std::max(o.handle_min_proud, tol) && s < o.handle_max_proud) {
        f(Ray::kProud, Eigen::Vector2d(qp.head<2>() + fix.shift), s, i, Eigen::Vector3d::Zero());
      } else if (s < -std::max(0.005, 1.5 * sz)) {
        // Where the ray C -> pw crosses the plane as this view sees it.
        const double lambda = (sc - corr) / (sc - raw);
        const Eigen::Vector3d q = to_plane * (C + lambda * (pw - C));
        f(Ray::kThrough, Eigen::Vector2d(q.head<2>() + fix.shift), s, i, Eigen::Vector3d::Zero());
      }
    }
  }
}

// The plane as one view sees it, s = a + b x + c y from the map plane (a
// registration error of a few mm and a tenth of a degree puts a whole front
// 1 cm in front of the map's plane in some views, where every point of it
// would look proud, a handle): a robust least-squares fit of the view's
// points near the plane, trimmed twice. Zero for a view with few points.
Eigen::Vector3d FitViewTilt(const PosedView& pv,
                            const MapPlane& plane,
                            const Eigen::Vector2d& lo,
                            const Eigen::Vector2d& hi) {
  const View& v = pv.view;
  const Eigen::Isometry3d to_plane = plane.T_world_plane.inverse() * pv.T_world_camera;
  if (plane.fit.normal.dot(pv.T_world_camera.translation()) + plane.fit.d < 0.2)
    return Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> pts;
  const PixelWindow win = WindowOf(pv, plane, lo, hi, 0.01, -0.03, 0.03);
  for (int row = OnGrid(win.r0, 3); row < win.r1; row += 3)
    for (int col = OnGrid(win.c0, 3); col < win.c1; col += 3) {
      const Eigen::Vector3f& pc = v.points[static_cast<std::size_t>(row) * v.width + col];
      if (!std::isfinite(pc.z()) || pc.z() <= 0) continue;
      const Eigen::Vector3d q = to_plane * pc.cast<double>();
      if (std::abs(q.z()) > 0.025 || q.x() < lo.x() || q.y() < lo.y() || q.x() >= hi.x() ||
          q.y() >= hi.y())
        continue;
      pts.push_back(q);
    }
  if (pts.size() < 200) return Eigen::Vector3d::Zero();
  std::vector<double> zs;
  for (const auto& q : pts) zs.push_back(q.z());
  std::nth_element(zs.begin(), zs.begin() + zs.size() / 2, zs.end());
  Eigen::Vector3d t(zs[zs.size() / 2], 0, 0);
  for (double band : {0.008, 0.004}) {
    Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
    Eigen::Vector3d b = Eigen::Vector3d::Zero();
    std::size_t used = 0;
    for (const auto& q : pts) {
      if (std::abs(q.z() - (t.x() + t.y() * q.x() + t.z() * q.y())) > band) continue;
      const Eigen::Vector3d row(1, q.x(), q.y());
      A += row * row.transpose();
      b += row * q.z();
      ++used;
    }
    if (used < 100) break;
    // A view that sees a sliver of the plane cannot tilt it: then only the offset.
    const Eigen::Vector3d cand = A.ldlt().solve(b);
    if (!cand.allFinite()) break;
    if (std::abs(cand.y()) < 0.02 && std::abs(cand.z()) < 0.02)
      t = cand;
    else
      t = Eigen::Vector3d(b.x() / A(0, 0), 0, 0);
  }
  // More than 2 cm is another surface, not registration error.
  if (std::abs(t.x()) > 0.02) return Eigen::Vector3d::Zero();
  return t;
}

void Vote(const PosedView& pv,
          const MapPlane& plane,
          const InterpretOptions& o,
          const ViewFix& fix,
          Raster& r) {
  const View& v = pv.view;
  int x, y;
  const Eigen::Vector2d lo = r.origin, hi = r.Centre(r.nx - 0.5, r.ny - 0.5);
  Visit(
      pv, plane, o, fix, 1, lo, hi,
      [&](Ray kind, const Eigen::Vector2d& q, double s, std::size_t i, const Eigen::Vector3d& dl) {
        if (!r.Cell(q, x, y)) return;
        const std::size_t k = r.Index(x, y);
        switch (kind) {
          case Ray::kHole:
            r.hole[k] += 1;
            r.hole_gray[k] += Gray(v, i);
            r.hole_sx[k] += static_cast<float>(dl.x() / -dl.z());
            r.hole_sy[k] += static_cast<float>(dl.y() / -dl.z());
            break;
          case Ray::kOn:
            r.on[k] += 1;
            r.on_gray[k] += Gray(v, i);
            break;
          case Ray::kProud:
            r.proud[k] += 1;
            r.proud_max[k] = std::max(r.proud_max[k], static_cast<float>(s));
            break;
          case Ray::kThrough:
            r.through[k] += 1;
            break;
        }
      });
}

// Registration error of a few mm blurs the 6 mm gaps between fronts when
// every view votes into one raster, yet within one view they are crisp. So
// each view is shifted in the plane onto the others before voting. Its
// features are the edges it sees: rays through the plane beside a pixel on
// it (a gap, the end of a front) and points proud of it beside one on it (a
// handle, a counter's edge), each an x feature where the edge runs up and a
// y feature where it runs along. Each axis is aligned on its own features,
// correlated with everyone else's splatted into a fine raster, over a range
// of shifts (groupwise, a few rounds; the median shift is removed so that
// the consensus stays where the poses put it): a counter top's long edge
// along a row of fronts, the same under any shift along it, would drown the
// gaps' peak in x if it were counted there. Views with few features on an
// axis keep their pose on it. Returns one fix per view; `sees` says which
// views have any sample on the plane's raster at all.
std::vector<ViewFix> AlignViewsOnPlane(const std::vector<PosedView>& views,
                                       const MapPlane& plane,
                                       const InterpretOptions& o,
                                       const Raster& r,
                                       std::vector<bool>& sees) {
  const std::size_t nv = views.size();
  std::vector<ViewFix> fix(nv);
  sees.assign(nv, false);
  constexpr double kCell = 0.002;         // m; the alignment raster
  constexpr int kReach = 6;               // cells searched each way a round (12 mm)
  constexpr std::size_t kMax = 2500;      // features per view and axis kept for the search
  constexpr std::size_t kMin = 40;        // fewer: the view keeps its pose on that axis
  constexpr double kMinFeatureCos = 0.7;  // features from rays within 45 degrees of the normal
  constexpr double kGain = 1.2;           // a move must gain this much above the floor
  const Eigen::Vector2d lo = r.origin;
  const int ax = static_cast<int>(std::ceil(r.nx * r.cell / kCell));
  const int ay = static_cast<int>(std::ceil(r.ny * r.cell / kCell));
  // feat[axis][view]: features locating the view along x (0) or y (1).
  std::vector<std::vector<Eigen::Vector2f>> feat[2] = {
      std::vector<std::vector<Eigen::Vector2f>>(nv), std::vector<std::vector<Eigen::Vector2f>>(nv)};
  const Eigen::Vector2d hi = r.origin + Eigen::Vector2d(r.nx * r.cell, r.ny * r.cell);
  for (std::size_t v = 0; v < nv; ++v) {
    std::size_t on = 0;
    fix[v].tilt = FitViewTilt(views[v], plane, lo, hi);
    // The view's pixels on a grid of every other pixel: what each says, and where.
    const View& im = views[v].view;
    const int gw = (im.width + 1) / 2, gh = (im.height + 1) / 2;
    std::vector<signed char> kind_at(static_cast<std::size_t>(gw) * gh, -1);
    std::vector<Eigen::Vector2f> q_at(kind_at.size());
    const Eigen::Vector3d eye =
        plane.T_world_plane.inverse() * views[v].T_world_camera.translation();
    Visit(views[v], plane, o, fix[v], 2, lo, hi,
          [&](Ray kind, const Eigen::Vector2d& q, double, std::size_t i, const Eigen::Vector3d&) {
            if (q.x() < lo.x() || q.y() < lo.y() || q.x() >= hi.x() || q.y() >= hi.y()) return;
            if (kind == Ray::kOn) ++on;
            // Seen at a slant, a gap shows one lip only and an edge the carcass
            // beside it: features biased by millimetres, the more the slant.
            if (eye.z() < kMinFeatureCos * (Eigen::Vector3d(q.x(), q.y(), 0) - eye).norm()) return;
            const std::size_t g =
                static_cast<std::size_t>(i / im.width / 2) * gw + (i % im.width) / 2;
            kind_at[g] = static_cast<signed char>(kind);
            q_at[g] = ((q - lo) / kCell).cast<float>();
          });
    const signed char kOn = static_cast<signed char>(Ray::kOn);
    for (int gy = 0; gy < gh; ++gy)
      for (int gx = 0; gx < gw; ++gx) {
        const std::size_t g = static_cast<std::size_t>(gy) * gw + gx;
        if (kind_at[g] != static_cast<signed char>(Ray::kThrough) &&
            kind_at[g] != static_cast<signed char>(Ray::kProud))
          continue;
        // The edge's direction from where its on-plane neighbours lie.
        bool across[2] = {false, false};
        for (const auto& [dx, dy] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
          const int nx = gx + dx, ny = gy + dy;
          if (nx < 0 || ny < 0 || nx >= gw || ny >= gh) continue;
          const std::size_t n = static_cast<std::size_t>(ny) * gw + nx;
          if (kind_at[n] != kOn) continue;
          const Eigen::Vector2f d = q_at[n] - q_at[g];
          across[std::abs(d.x()) >= std::abs(d.y()) ? 0 : 1] = true;
        }
        for (int a = 0; a < 2; ++a)
          if (across[a]) feat[a][v].push_back(q_at[g]);
      }
    sees[v] = on > 0 || !feat[0][v].empty() || !feat[1][v].empty();
    for (auto& f : feat)
      if (f[v].size() > kMax) {
        // An even thinning keeps the pattern's shape.
        std::vector<Eigen::Vector2f> kept;
        const double step = static_cast<double>(f[v].size()) / kMax;
        for (double k = 0; k < static_cast<double>(f[v].size()); k += step)
          kept.push_back(f[v][static_cast<std::size_t>(k)]);
        f[v] = std::move(kept);
      }
  }
  for (int a = 0; a < 2; ++a) {
    const std::vector<std::vector<Eigen::Vector2f>>& fa = feat[a];
    std::vector<float> acc(static_cast<std::size_t>(ax) * ay, 0.f);
    // A tent of radius 2 cells: a view off by a few mm still feels the pull.
    auto splat = [&](std::size_t v, float sign) {
      const Eigen::Vector2f sh = (fix[v].shift / kCell).cast<float>();
      for (const auto& p : fa[v]) {
        const int cx = static_cast<int>(std::floor(p.x() + sh.x()));
        const int cy = static_cast<int>(std::floor(p.y() + sh.y()));
        for (int dy = -2; dy <= 2; ++dy)
          for (int dx = -2; dx <= 2; ++dx) {
            const int x = cx + dx, y = cy + dy;
            if (x < 0 || y < 0 || x >= ax || y >= ay) continue;
            acc[static_cast<std::size_t>(y) * ax + x] +=
                sign * static_cast<float>((3 - std::abs(dx)) * (3 - std::abs(dy)));
          }
      }
    };
    for (std::size_t v = 0; v < nv; ++v) splat(v, 1.f);
    auto score = [&](std::size_t v, int sx, int sy) {
      double sum = 0;
      for (const auto& p : fa[v]) {
        const int x = static_cast<int>(std::floor(p.x())) + sx;
        const int y = static_cast<int>(std::floor(p.y())) + sy;
        if (x < 0 || y < 0 || x >= ax || y >= ay) continue;
        sum += acc[static_cast<std::size_t>(y) * ax + x];
      }
      return sum;
    };
    for (int round = 0; round < 3; ++round) {
      bool moved = false;
      for (std::size_t v = 0; v < nv; ++v) {
        if (fa[v].size() < kMin) continue;
        splat(v, -1.f);
        const int c[2] = {static_cast<int>(std::lround(fix[v].shift.x() / kCell)),
                          static_cast<int>(std::lround(fix[v].shift.y() / kCell))};
        const double here = score(v, c[0], c[1]);
        double best = here, floor = here;
        int bs = c[a];
        for (int s = c[a] - kReach; s <= c[a] + kReach; ++s) {
          if (std::abs(s) > 2 * kReach) continue;
          const double sc = a == 0 ? score(v, s, c[1]) : score(v, c[0], s);
          floor = std::min(floor, sc);
          if (sc > best) {
            best = sc;
            bs = s;
          }
        }
        // Only a clear gain moves a view: flat scores are no evidence.
        if (best - floor > kGain * (here - floor) && bs != c[a]) {
          fix[v].shift[a] = bs * kCell;
          moved = true;
        }
        splat(v, 1.f);
      }
      if (!moved) break;
    }
    std::vector<double> m;
    for (std::size_t v = 0; v < nv; ++v)
      if (fa[v].size() >= kMin) m.push_back(fix[v].shift[a]);
    if (!m.empty()) {
      std::nth_element(m.begin(), m.begin() + m.size() / 2, m.end());
      const double med = m[m.size() / 2];
      for (std::size_t v = 0; v < nv; ++v)
        if (fa[v].size() >= kMin) fix[v].shift[a] -= med;
    }
  }
  return fix;
}

struct Box2 {
  double x0, y0, x1, y1;  // plane coordinates, m
  Eigen::Vector2d Centre() const { return {0.5 * (x0 + x1), 0.5 * (y0 + y1)}; }
  double w() const { return x1 - x0; }
  double h() const { return y1 - y0; }
};

// The rectangle of a component, robust to ragged edges: the columns (rows)
// holding at least a third of the fullest column's (row's) cells.
Box2 RobustBox(const cv::Mat& labels, int label, const cv::Rect& bb, const Raster& r) {
  std::vector<int> cols(bb.width, 0), rows(bb.height, 0);
  for (int y = bb.y; y < bb.y + bb.height; ++y)
    for (int x = bb.x; x < bb.x + bb.width; ++x)
      if (labels.at<int>(y, x) == label) {
        ++cols[x - bb.x];
        ++rows[y - bb.y];
      }
  auto range = [](const std::vector<int>& h, int& a, int& b) {
    const int mx = *std::max_element(h.begin(), h.end());
    a = 0;
    b = static_cast<int>(h.size()) - 1;
    while (a < b && h[a] * 3 < mx) ++a;
    while (b > a && h[b] * 3 < mx) --b;
  };
  int a, b, c, e;
  range(cols, a, b);
  range(rows, c, e);
  const Eigen::Vector2d lo = r.origin + Eigen::Vector2d((bb.x + a) * r.cell, (bb.y + c) * r.cell);
  const Eigen::Vector2d hi =
      r.origin + Eigen::Vector2d((bb.x + b + 1) * r.cell, (bb.y + e + 1) * r.cell);
  return {lo.x(), lo.y(), hi.x(), hi.y()};
}

double Median(std::vector<float> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// The fronts and handles of one front plane (index pi of the map's planes):
// handle and front indices in `out` are its own.
struct PlaneFronts {
  std::vector<Front> fronts;
  std::vector<Handle3d> handles;
};

void FrontsOfPlane(const std::vector<PosedView>& views,
                   const InterpretOptions& o,
                   const MapPlane& plane,
                   int pi,
                   PlaneFronts& out) {
  Raster r;
  r.cell = o.front_cell;
  const double margin = 0.05;
  r.origin = plane.min - Eigen::Vector2d::Constant(margin);
  r.nx = static_cast<int>(std::ceil((plane.max.x() - plane.min.x() + 2 * margin) / r.cell));
  r.ny = static_cast<int>(std::ceil((plane.max.y() - plane.min.y() + 2 * margin) / r.cell));
  if (static_cast<double>(r.nx) * r.ny > 8e6) return;  // not a cabinet front (> 8 m^2 at 1 mm)
  const std::size_t cells = static_cast<std::size_t>(r.nx) * r.ny;
  for (auto* a : {&r.on, &r.through, &r.proud, &r.hole, &r.proud_max, &r.on_gray, &r.hole_gray,
                  &r.hole_sx, &r.hole_sy})
    a->assign(cells, 0.f);
  std::vector<bool> sees;
  const std::vector<ViewFix> fix = o.align_views_on_fronts
                                       ? AlignViewsOnPlane(views, plane, o, r, sees)
                                       : std::vector<ViewFix>(views.size());
  for (std::size_t v = 0; v < views.size(); ++v)
    if (sees.empty() || sees[v]) Vote(views[v], plane, o, fix[v], r);

  // Masks.
  cv::Mat surf(r.ny, r.nx, CV_8U), gap(r.ny, r.nx, CV_8U), proud(r.ny, r.nx, CV_8U),
      hole(r.ny, r.nx, CV_8U);
  for (int y = 0; y < r.ny; ++y)
    for (int x = 0; x < r.nx; ++x) {
      const std::size_t k = r.Index(x, y);
      const float on = r.on[k], th = r.through[k], pr = r.proud[k], ho = r.hole[k];
      gap.at<uchar>(y, x) = th >= 1 && th > on ? 255 : 0;
      proud.at<uchar>(y, x) = pr >= 2 && pr > on ? 255 : 0;
      hole.at<uchar>(y, x) = ho >= 3 && ho >= 0.5f * on ? 255 : 0;
      surf.at<uchar>(y, x) =
          (on >= 1 && on >= th) || proud.at<uchar>(y, x) || hole.at<uchar>(y, x) ? 255 : 0;
    }
  cv::Mat cedge(r.ny, r.nx, CV_8U, cv::Scalar(0));
  // Colour edges between fronts of different colour (an oven beside a
  // cupboard) cut like gaps: a grey step well above the plane's usual
  // (median/MAD) step between cells two apart.
  {
    auto grey = [&](int x, int y) {
      const std::size_t k = r.Index(x, y);
      return r.on[k] > 0 ? r.on_gray[k] / r.on[k] : -1.f;
    };
    std::vector<float> steps;
    std::vector<float> step_x(cells, 0.f), step_y(cells, 0.f);
    for (int y = 2; y + 2 < r.ny; ++y)
      for (int x = 2; x + 2 < r.nx; ++x) {
        const float a = grey(x - 2, y), b = grey(x + 2, y), c = grey(x, y - 2), e = grey(x, y + 2);
        if (a >= 0 && b >= 0) step_x[r.Index(x, y)] = std::abs(a - b);
        if (c >= 0 && e >= 0) step_y[r.Index(x, y)] = std::abs(c - e);
        if ((x + y) % 7 == 0 && a >= 0 && b >= 0) steps.push_back(std::abs(a - b));
      }
    const double step_med = Median(steps);
    const double limit = std::max(30.0, step_med + 8.0 * 1.4826 * step_med);
    for (int y = 0; y < r.ny; ++y)
      for (int x = 0; x < r.nx; ++x) {
        const std::size_t k = r.Index(x, y);
        if (step_x[k] > limit || step_y[k] > limit) cedge.at<uchar>(y, x) = 255;
      }
  }
  const cv::Mat k3 = cv::getStructuringElement(cv::MORPH_RECT, {3, 3});
  cv::Mat front_mask;
  cv::morphologyEx(surf, front_mask, cv::MORPH_CLOSE, k3);
  front_mask.setTo(0, gap);
  cv::morphologyEx(front_mask, front_mask, cv::MORPH_OPEN,
                   cv::getStructuringElement(cv::MORPH_RECT, {5, 5}));
  // Cut along gap lines: columns/rows of a component where gaps are many.
  for (int pass = 0; pass < 2; ++pass) {
    cv::Mat lab, stats, cents;
    const int nl = cv::connectedComponentsWithStats(front_mask, lab, stats, cents, 4, CV_32S);
    for (int l = 1; l < nl; ++l) {
      const cv::Rect bb(stats.at<int>(l, 0), stats.at<int>(l, 1), stats.at<int>(l, 2),
                        stats.at<int>(l, 3));
      if (bb.width < 10 || bb.height < 10) continue;
      for (int x = bb.x; x < bb.x + bb.width; ++x) {
        int g = 0, ce = 0;
        for (int y = bb.y; y < bb.y + bb.height; ++y) {
          g += gap.at<uchar>(y, x) > 0;
          ce += cedge.at<uchar>(y, x) > 0;
        }
        // A colour edge cuts only where it runs the whole component: a
        // window or a pattern inside a front does not.
        if (g > 0.15 * bb.height || ce > 0.8 * bb.height)
          for (int y = bb.y; y < bb.y + bb.height; ++y)
            if (lab.at<int>(y, x) == l) front_mask.at<uchar>(y, x) = 0;
      }
      for (int y = bb.y; y < bb.y + bb.height; ++y) {
        int g = 0, ce = 0;
        for (int x = bb.x; x < bb.x + bb.width; ++x) {
          g += gap.at<uchar>(y, x) > 0;
          ce += cedge.at<uchar>(y, x) > 0;
        }
        if (g > 0.15 * bb.width || ce > 0.8 * bb.width)
          for (int x = bb.x; x < bb.x + bb.width; ++x)
            if (lab.at<int>(y, x) == l) front_mask.at<uchar>(y, x) = 0;
      }
    }
  }
  cv::Mat lab, stats, cents;
  const int nl = cv::connectedComponentsWithStats(front_mask, lab, stats, cents, 4, CV_32S);
  std::vector<int> front_of_label(nl, -1);
  const std::size_t first_front = 0;
  std::vector<Box2> boxes(nl);
  for (int l = 1; l < nl; ++l) {
    const cv::Rect bb(stats.at<int>(l, 0), stats.at<int>(l, 1), stats.at<int>(l, 2),
                      stats.at<int>(l, 3));
    const double area = stats.at<int>(l, 4) * r.cell * r.cell;
    if (area < 0.03) continue;
    const Box2 b = RobustBox(lab, l, bb, r);
    if (b.w() < 0.15 || b.h() < 0.15 || b.w() > 1.5 || b.h() > 2.3) continue;
    boxes[l] = b;
    Front f;
    f.plane = pi;
    f.width = b.w();
    f.height = b.h();
    f.T_world_front = plane.T_world_plane;
    f.T_world_front.translation() =
        plane.T_world_plane * Eigen::Vector3d(b.Centre().x(), b.Centre().y(), 0.0);
    front_of_label[l] = static_cast<int>(out.fronts.size());
    out.fronts.push_back(f);
  }

  // Front colour (median/MAD of on-plane cells' mean grey) per label.
  std::vector<std::vector<float>> grays(nl);
  for (int y = 0; y < r.ny; ++y)
    for (int x = 0; x < r.nx; ++x) {
      const int l = lab.at<int>(y, x);
      const std::size_t k = r.Index(x, y);
      if (l > 0 && front_of_label[l] >= 0 && r.on[k] >= 1)
        grays[l].push_back(r.on_gray[k] / r.on[k]);
    }
  std::vector<double> med(nl, 0), mad(nl, 0);
  for (int l = 1; l < nl; ++l) {
    med[l] = Median(grays[l]);
    std::vector<float> dev;
    for (float g : grays[l]) dev.push_back(std::abs(g - static_cast<float>(med[l])));
    mad[l] = Median(dev);
  }

  // Handles: clusters of proud cells, then of hole cells.
  auto add_handles = [&](const cv::Mat& mask, bool specular) {
    cv::Mat m, hl, hs, hc;
    cv::morphologyEx(mask, m, cv::MORPH_CLOSE, k3);
    // Runs longer than any handle (a counter top's edge along the fronts)
    // come out first: blurred by poses a few mm off, they would join the
    // handles beside them into one component too big to be a handle.
    const int run = static_cast<int>(std::ceil(0.4 / r.cell));
    for (const cv::Size ks : {cv::Size(run, 1), cv::Size(1, run)}) {
      cv::Mat longest;
      cv::morphologyEx(m, longest, cv::MORPH_OPEN, cv::getStructuringElement(cv::MORPH_RECT, ks));
      cv::dilate(longest, longest, k3);
      m.setTo(0, longest);
    }
    const int nh = cv::connectedComponentsWithStats(m, hl, hs, hc, 8, CV_32S);
    for (int h = 1; h < nh; ++h) {
      const cv::Rect bb(hs.at<int>(h, 0), hs.at<int>(h, 1), hs.at<int>(h, 2), hs.at<int>(h, 3));
      const double w = bb.width * r.cell, ht = bb.height * r.cell;
      const double lo = std::min(w, ht), hi = std::max(w, ht);
      if (hs.at<int>(h, 4) < 8 || lo < 0.008 || lo > 0.06 || hi > 0.36) continue;
      Eigen::Vector2d c = r.Centre(bb.x + 0.5 * bb.width - 0.5, bb.y + 0.5 * bb.height - 0.5);
      int cx, cy;
      if (!r.Cell(c, cx, cy)) continue;
      // The front it is on: the label under it, or the box containing it.
      int fl = -1;
      for (int l = 1; l < nl; ++l) {
        if (front_of_label[l] < 0) continue;
        const Box2& b = boxes[l];
        if (c.x() > b.x0 + 0.005 && c.x() < b.x1 - 0.005 && c.y() > b.y0 + 0.005 &&
            c.y() < b.y1 - 0.005)
          fl = l;
      }
      if (fl < 0) continue;
      double depth = 0.03;
      double conf = 0.9;
      if (!specular) {
        float mx = 0;
        for (int y = bb.y; y < bb.y + bb.height; ++y)
          for (int x = bb.x; x < bb.x + bb.width; ++x)
            if (hl.at<int>(y, x) == h) mx = std::max(mx, r.proud_max[r.Index(x, y)]);
        depth = mx;
      } else {
        // A specular handle shows in colour: how far its holes' grey stands out of
        // the front's (median/MAD) weighs the confidence. The renderer's chrome is
        // often as bright as a light front, so it is no gate.
        double g = 0, cnt = 0, sx = 0, sy = 0, rays = 0;
        for (int y = bb.y; y < bb.y + bb.height; ++y)
          for (int x = bb.x; x < bb.x + bb.width; ++x) {
            const std::size_t k = r.Index(x, y);
            if (hl.at<int>(y, x) == h && r.hole[k] > 0) {
              g += r.hole_gray[k] / r.hole[k];
              ++cnt;
              sx += r.hole_sx[k];
              sy += r.hole_sy[k];
              rays += r.hole[k];
            }
          }
        if (cnt == 0) continue;
        const double contrast = std::abs(g / cnt - med[fl]) / (1.4826 * mad[fl] + 2.0);
        conf = std::min(0.95, 0.6 + 0.05 * contrast);
        // The holes are the handle's shadow cast along the rays onto the front:
        // move back up the mean ray to the standoff of a bar (2.3 cm).
        c -= kSpecularStandoff * Eigen::Vector2d(sx / rays, sy / rays);
        depth = 2 * kSpecularStandoff;
      }
      // Proud geometry where a specular cluster is: one handle, not two.
      bool dup = false;
      for (int hi2 : out.fronts[front_of_label[fl]].handles) {
        const Handle3d& other = out.handles[hi2];
        const Eigen::Vector3d l = plane.T_world_plane.inverse() * other.position;
        if (std::abs(l.x() - c.x()) < 0.5 * (other.size.x() + w) &&
            std::abs(l.y() - c.y()) < 0.5 * (other.size.y() + ht))
          dup = true;
      }
      if (dup) continue;
      Handle3d hd;
      hd.front = front_of_label[fl];
      hd.position = plane.T_world_plane *
                    Eigen::Vector3d(c.x(), c.y(), specular ? kSpecularCentre : 0.5 * depth);
      hd.size = Eigen::Vector3d(w, ht, depth);
      hd.bar = hi > 0.06;
      hd.vertical = ht > w;
      hd.specular = specular;
      hd.confidence = conf;
      out.fronts[hd.front].handles.push_back(static_cast<int>(out.handles.size()));
      out.handles.push_back(hd);
    }
  };
  add_handles(proud, false);
  add_handles(hole, true);

  // A drawer stack whose gaps no view saw through: split a front between
  // horizontal handles stacked one above the other, on the row between
  // them with the most gap cells (the middle when there is none).
  const std::size_t plane_fronts_end = out.fronts.size();
  for (std::size_t fi = first_front; fi < plane_fronts_end; ++fi) {
    std::vector<int> hs = out.fronts[fi].handles;
    if (hs.size() < 2) continue;
    const Eigen::Isometry3d to_plane = plane.T_world_plane.inverse();
    auto hy = [&](int h) { return (to_plane * out.handles[h].position).y(); };
    std::sort(hs.begin(), hs.end(), [&](int a, int b) { return hy(a) < hy(b); });
    bool stacked = true;
    for (std::size_t k = 0; k < hs.size(); ++k) {
      const Handle3d& h = out.handles[hs[k]];
      stacked = stacked && h.bar && !h.vertical;
      if (k > 0)
        stacked = stacked && hy(hs[k]) - hy(hs[k - 1]) >
                                 0.5 * (h.size.y() + out.handles[hs[k - 1]].size.y()) + 0.03;
    }
    if (!stacked) continue;
    const Front whole = out.fronts[fi];
    const Eigen::Vector3d centre = to_plane * whole.T_world_front.translation();
    const double x0 = centre.x() - 0.5 * whole.width, x1 = centre.x() + 0.5 * whole.width;
    std::vector<double> cuts = {centre.y() - 0.5 * whole.height};
    for (std::size_t k = 1; k < hs.size(); ++k) {
      const double lo = hy(hs[k - 1]) + 0.5 * out.handles[hs[k - 1]].size.y() + 0.01;
      const double hi = hy(hs[k]) - 0.5 * out.handles[hs[k]].size.y() - 0.01;
      double best = 0.5 * (lo + hi);
      int best_count = 0;
      for (double yy = lo; yy <= hi; yy += r.cell) {
        int count = 0;
        for (double xx = x0; xx <= x1; xx += r.cell) {
          int cx, cy;
          if (r.Cell({xx, yy}, cx, cy)) count += gap.at<uchar>(cy, cx) > 0;
        }
        if (count > best_count) {
          best_count = count;
          best = yy;
        }
      }
      cuts.push_back(best);
    }
    cuts.push_back(centre.y() + 0.5 * whole.height);
    for (std::size_t k = 0; k < hs.size(); ++k) {
      Front f = whole;
      f.height = cuts[k + 1] - cuts[k];
      f.T_world_front.translation() =
          plane.T_world_plane * Eigen::Vector3d(centre.x(), 0.5 * (cuts[k] + cuts[k + 1]), 0);
      f.handles = {hs[k]};
      const std::size_t index = k == 0 ? fi : out.fronts.size();
      out.handles[hs[k]].front = static_cast<int>(index);
      if (k == 0)
        out.fronts[fi] = f;
      else
        out.fronts.push_back(f);
    }
  }
}

}  // namespace

Status FindFrontsAndHandles(const std::vector<PosedView>& views,
                            const InterpretOptions& o,
                            SemanticMap& map) {
  try {
    const Eigen::Vector3d up = map.up;
    // Front planes are independent: two workers, merged in plane order so
    // that the map does not depend on which worker finished first.
    std::vector<int> todo;
    for (int pi = 0; pi < static_cast<int>(map.planes.size()); ++pi)
      if (map.planes[pi].klass == PlaneClass::kFront && map.planes[pi].area >= 0.05)
        todo.push_back(pi);
    std::vector<PlaneFronts> found(todo.size());
    std::vector<std::string> failed(todo.size());
    std::atomic<std::size_t> next{0};
    auto work = [&] {
      for (;;) {
        const std::size_t k = next.fetch_add(1);
        if (k >= todo.size()) break;
        try {
          FrontsOfPlane(views, o, map.planes[todo[k]], todo[k], found[k]);
        } catch (const std::exception& e) {
          failed[k] = e.what();
        }
      }
    };
    {
      std::vector<std::thread> pool;
      if (todo.size() > 1) pool.emplace_back(work);
      work();
      for (auto& t : pool) t.join();
    }
    for (std::size_t k = 0; k < todo.size(); ++k) {
      if (!failed[k].empty()) return InternalError("interpret: fronts: " + failed[k]);
      const int front0 = static_cast<int>(map.fronts.size());
      const int handle0 = static_cast<int>(map.handles.size());
      for (Front& f : found[k].fronts) {
        for (int& h : f.handles) h += handle0;
        map.fronts.push_back(std::move(f));
      }
      for (Handle3d& h : found[k].handles) {
        h.front += front0;
        map.handles.push_back(h);
      }
    }

    // Classes; fronts without a handle are not kept (SOM+ opens fronts by their handles).
    std::vector<Front> kept;
    std::vector<int> new_index(map.fronts.size(), -1);
    for (std::size_t i = 0; i < map.fronts.size(); ++i) {
      Front f = map.fronts[i];
      if (f.handles.empty()) continue;
      // The handle it opens by: the one deepest inside it (an edge of the
      // front, where a wall cupboard's underside leaves depth holes, can give
      // a cluster along its border, the first found when it is the bottom).
      int opener = f.handles.front();
      double deepest = -1e9;
      for (int hi : f.handles) {
        const Handle3d& c = map.handles[hi];
        const Eigen::Vector3d lc = f.T_world_front.inverse() * c.position;
        const double inside = std::min(0.5 * (f.width - c.size.x()) - std::abs(lc.x()),
                                       0.5 * (f.height - c.size.y()) - std::abs(lc.y()));
        if (inside > deepest) {
          deepest = inside;
          opener = hi;
        }
      }
      const Handle3d& h = map.handles[opener];
      const Eigen::Vector3d l = f.T_world_front.inverse() * h.position;
      if (f.height > 1.2) {
        f.klass = FrontClass::kAppliance;  // a tall unit's door: fridge
        f.hinge = l.x() > 0 ? HingeSide::kLeft : HingeSide::kRight;
        f.confidence = 0.7;
      } else if (!h.vertical && h.bar && f.height < 0.45 && f.width > f.height) {
        f.klass = FrontClass::kDrawer;
        f.confidence = 0.9;
      } else if (!h.vertical && h.bar) {
        f.klass = FrontClass::kAppliance;  // oven, dishwasher: a bar along the top, hinge below
        f.hinge = HingeSide::kBottom;
        f.confidence = 0.75;
      } else {
        f.klass = FrontClass::kDoor;
        f.hinge = l.x() > 0 ? HingeSide::kLeft : HingeSide::kRight;
        f.confidence = std::abs(l.x()) > 0.25 * f.width ? 0.9 : 0.6;
      }
      new_index[i] = static_cast<int>(kept.size());
      kept.push_back(f);
    }
    std::vector<Handle3d> handles;
    for (Front& f : kept) {
      std::vector<int> hs;
      for (int h : f.handles) {
        Handle3d hd = map.handles[h];
        hd.front = static_cast<int>(&f - kept.data());
        hs.push_back(static_cast<int>(handles.size()));
        handles.push_back(hd);
      }
      f.handles = hs;
    }
    map.fronts = std::move(kept);
    map.handles = std::move(handles);

    // Cabinets: fronts stacked in one column of a plane, extruded back to the wall behind.
    std::vector<bool> used(map.fronts.size(), false);
    for (std::size_t i = 0; i < map.fronts.size(); ++i) {
      if (used[i]) continue;
      const Front& f = map.fronts[i];
      const Eigen::Isometry3d Tp = map.planes[f.plane].T_world_plane;
      auto box_of = [&](const Front& g) {
        const Eigen::Vector3d c = Tp.inverse() * g.T_world_front.translation();
        return Box2{c.x() - 0.5 * g.width, c.y() - 0.5 * g.height, c.x() + 0.5 * g.width,
                    c.y() + 0.5 * g.height};
      };
      Box2 u = box_of(f);
      Cabinet cab;
      cab.fronts.push_back(static_cast<int>(i));
      used[i] = true;
      for (std::size_t j = i + 1; j < map.fronts.size(); ++j) {
        if (used[j] || map.fronts[j].plane != f.plane) continue;
        const Box2 b = box_of(map.fronts[j]);
        const double ov = std::min(u.x1, b.x1) - std::max(u.x0, b.x0);
        if (ov > 0.8 * std::min(u.w(), b.w()) && std::abs(u.w() - b.w()) < 0.05 &&
            (map.fronts[j].klass == FrontClass::kDrawer || f.klass == FrontClass::kDrawer)) {
          u = {std::min(u.x0, b.x0), std::min(u.y0, b.y0), std::max(u.x1, b.x1),
               std::max(u.y1, b.y1)};
          cab.fronts.push_back(static_cast<int>(j));
          used[j] = true;
        }
      }
      // The nearest wall behind, parallel to the front.
      const Eigen::Vector3d n = map.planes[f.plane].fit.normal;
      const Eigen::Vector3d c = Tp * Eigen::Vector3d(u.Centre().x(), u.Centre().y(), 0);
      double depth = -1;
      for (const MapPlane& w : map.planes) {
        if (w.klass != PlaneClass::kWall || w.fit.normal.dot(n) < 0.95) continue;
        const double dist = w.fit.normal.dot(c) + w.fit.d;
        if (dist > 0.1 && dist < 1.0 && (depth < 0 || dist < depth)) depth = dist;
      }
      if (depth < 0) continue;
      cab.size = Eigen::Vector3d(u.w(), u.h(), depth);
      cab.T_world_box = Tp;
      cab.T_world_box.translation() = c - n * (0.5 * depth);
      map.cabinets.push_back(cab);
    }
    (void)up;
  } catch (const std::exception& e) {
    return InternalError(std::string("interpret: fronts: ") + e.what());
  }
  return Status::Ok();
}

}  // namespace somkb::mapping::internal
