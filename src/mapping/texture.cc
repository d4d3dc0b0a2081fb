// SPDX-License-Identifier: BSD-3-Clause
//
// Texturing (see texture.h for the method and why): charts by normal-cone
// growth, orthographic chart maps, skyline packing, per-face view selection with
// a z-buffer, least-squares exposure levelling, and the bake.
#include "somkb/mapping/texture.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <initializer_list>
#include <limits>
#include <numeric>
#include <opencv2/imgproc.hpp>
#include <thread>
#include <unordered_map>

namespace somkb::mapping {
namespace {

using Clock = std::chrono::steady_clock;
constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();

// Runs fn(i) for i in [0, n) on `threads` threads (work handed out one by one).
template <typename Fn>
void ParallelFor(std::size_t n, int threads, Fn&& fn) {
  std::atomic<std::size_t> next{0};
  auto work = [&]() {
    for (;;) {
      const std::size_t i = next.fetch_add(1);
      if (i >= n) break;
      fn(i);
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads && static_cast<std::size_t>(t) < n; ++t) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
}

// Barycentric coordinates of p in triangle (a, b, c) in 2-D; false when degenerate.
bool Barycentric(const Eigen::Vector2d& a,
                 const Eigen::Vector2d& b,
                 const Eigen::Vector2d& c,
                 const Eigen::Vector2d& p,
                 Eigen::Vector3d& w) {
  const double det = (b.y() - c.y()) * (a.x() - c.x()) + (c.x() - b.x()) * (a.y() - c.y());
  if (std::abs(det) < 1e-12) return false;
  w.x() = ((b.y() - c.y()) * (p.x() - c.x()) + (c.x() - b.x()) * (p.y() - c.y())) / det;
  w.y() = ((c.y() - a.y()) * (p.x() - c.x()) + (a.x() - c.x()) * (p.y() - c.y())) / det;
  w.z() = 1.0 - w.x() - w.y();
  return true;
}

// Visits the texel centres (x + 0.5, y + 0.5) inside triangle (a, b, c) of a
// w x h grid (inclusive of edges up to eps), with their barycentrics.
template <typename Fn>
void RasteriseUv(const Eigen::Vector2d& a,
                 const Eigen::Vector2d& b,
                 const Eigen::Vector2d& c,
                 int w,
                 int h,
                 double eps,
                 Fn&& fn) {
  const int x0 = std::max(0, static_cast<int>(std::floor(std::min({a.x(), b.x(), c.x()}))));
  const int x1 = std::min(w - 1, static_cast<int>(std::ceil(std::max({a.x(), b.x(), c.x()}))));
  const int y0 = std::max(0, static_cast<int>(std::floor(std::min({a.y(), b.y(), c.y()}))));
  const int y1 = std::min(h - 1, static_cast<int>(std::ceil(std::max({a.y(), b.y(), c.y()}))));
  Eigen::Vector3d bc;
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) {
      if (!Barycentric(a, b, c, {x + 0.5, y + 0.5}, bc)) return;
      if (bc.minCoeff() < -eps) continue;
      fn(x, y, bc);
    }
}

// Bilinear colour of an RGB image at pixel coordinates (u, r) (pixel centres at integers).
Eigen::Vector3f Sample(const PosedImage& img, double u, double r) {
  const int w = img.intrinsics.width, h = img.intrinsics.height;
  u = std::clamp(u, 0.0, w - 1.001);
  r = std::clamp(r, 0.0, h - 1.001);
  const int x = static_cast<int>(u), y = static_cast<int>(r);
  const float fx = static_cast<float>(u - x), fy = static_cast<float>(r - y);
  auto px = [&](int xx, int yy) {
    const auto& c = img.rgb[static_cast<std::size_t>(yy) * w + xx];
    return Eigen::Vector3f(c[0], c[1], c[2]);
  };
  return (px(x, y) * (1 - fx) + px(x + 1, y) * fx) * (1 - fy) +
         (px(x, y + 1) * (1 - fx) + px(x + 1, y + 1) * fx) * fy;
}

// The direction (radians) of a side of the smallest-area rectangle around
// the points (OpenCV's rotating calipers on their hull). The points are
// taken relative to their first so that float keeps sub-micrometre steps.
double MinAreaRectangleAngle(const std::vector<Eigen::Vector2d>& p) {
  if (p.empty()) return 0;
  std::vector<cv::Point2f> q;
  q.reserve(p.size());
  for (const Eigen::Vector2d& x : p)
    q.emplace_back(static_cast<float>(x.x() - p[0].x()), static_cast<float>(x.y() - p[0].y()));
  const cv::RotatedRect r = cv::minAreaRect(q);
  cv::Point2f corner[4];
  r.points(corner);
  const cv::Point2f side = corner[1] - corner[0];
  if (side.x == 0 && side.y == 0) return 0;
  return std::atan2(static_cast<double>(side.y), static_cast<double>(side.x));
}

struct Chart {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  // Orthographic map: s = x . axis_u, t = x . axis_v (set by the fit).
  Eigen::Vector3d axis_u = Eigen::Vector3d::UnitX(), axis_v = Eigen::Vector3d::UnitY();
  std::vector<std::uint32_t> faces;
  Eigen::Vector2d min2 = Eigen::Vector2d::Zero(), max2 = Eigen::Vector2d::Zero();  // map extent (m)
  int w = 0, h = 0;  // texels incl. padding
  int x = 0, y = 0;  // atlas placement
};

// Turns a chart's map by 90 degrees (a proper rotation: no mirror). The new
// origin puts the texel centres where they were, so the overlap test made
// before packing still holds.
void RotateChart(Chart& c, double texel, int padding) {
  const Eigen::Vector3d u = c.axis_u;
  c.axis_u = c.axis_v;
  c.axis_v = -u;
  const Eigen::Vector2d lo = c.min2;
  const double extent = (c.w - 2 * padding) * texel;
  c.min2 = Eigen::Vector2d(lo.y(), -(lo.x() + extent));
  c.max2 = Eigen::Vector2d(c.max2.y(), -lo.x());
  std::swap(c.w, c.h);
}

// Bottom-left skyline packing of the charts' rectangles into `width`
// columns, tallest first, each placed in whichever orientation ends lower;
// returns the height used (placements and turns in `placed`).
struct Placement {
  int x = 0, y = 0;
  bool turned = false;
};
int Skyline(const std::vector<Chart>& charts,
            const std::vector<std::size_t>& order,
            int width,
            std::vector<Placement>& placed) {
  struct Segment {
    int x, y, w;
  };
  std::vector<Segment> sky{{0, 0, width}};
  placed.assign(charts.size(), {});
  int top = 0;
  for (std::size_t ci : order) {
    int best_y = std::numeric_limits<int>::max(), best_i = -1, best_w = 0, best_h = 0;
    bool best_turn = false;
    for (int turn = 0; turn < 2; ++turn) {
      const int w = turn ? charts[ci].h : charts[ci].w, h = turn ? charts[ci].w : charts[ci].h;
      if (w > width) continue;
      for (std::size_t i = 0; i < sky.size(); ++i) {
        if (sky[i].x + w > width) break;
        int y = 0, covered = 0;
        for (std::size_t j = i; j < sky.size() && covered < w; ++j) {
          y = std::max(y, sky[j].y);
          covered = sky[j].x + sky[j].w - sky[i].x;
        }
        if (y + h < best_y + best_h || (y + h == best_y + best_h && y < best_y)) {
          best_y = y;
          best_h = h;
          best_w = w;
          best_i = static_cast<int>(i);
          best_turn = turn != 0;
        }
      }
    }
    if (best_i < 0) return std::numeric_limits<int>::max();
    const int x = sky[static_cast<std::size_t>(best_i)].x;
    placed[ci] = {x, best_y, best_turn};
    top = std::max(top, best_y + best_h);
    // The new segment replaces what it covers; a segment it covers partly keeps its rest.
    std::vector<Segment> next(sky.begin(), sky.begin() + best_i);
    next.push_back({x, best_y + best_h, best_w});
    for (std::size_t j = static_cast<std::size_t>(best_i); j < sky.size(); ++j) {
      const int end = sky[j].x + sky[j].w;
      if (end <= x + best_w) continue;
      const int start = std::max(sky[j].x, x + best_w);
      next.push_back({start, sky[j].y, end - start});
    }
    // Neighbours at one height merge, so the skyline stays short.
    sky.clear();
    for (const Segment& g : next) {
      if (!sky.empty() && sky.back().y == g.y)
        sky.back().w += g.w;
      else
        sky.push_back(g);
    }
  }
  return top;
}

// Packs the charts into the smallest atlas (by area) of a few widths near
// the square root of their total area; false when none fits within
// max_size in both directions.
// Packs at a few atlas widths around the square root of the area to place
// and keeps the smallest atlas: `pack(width, placed)` returns the height.
template <typename P, typename PackFn>
bool BestAtlasWidth(std::initializer_list<double> factors,
                    double area_to_place,
                    int widest,
                    int max_size,
                    PackFn pack,
                    std::vector<P>& best,
                    int& atlas_w,
                    int& atlas_h) {
  double best_area = std::numeric_limits<double>::infinity();
  std::vector<P> placed;
  for (double f : factors) {
    const int width = std::min(
        max_size, std::max(widest, static_cast<int>(std::ceil(std::sqrt(area_to_place) * f))));
    const int height = pack(width, placed);
    if (height > max_size) continue;
    const double area = static_cast<double>(width) * height;
    if (area < best_area) {
      best_area = area;
      best = placed;
      atlas_w = width;
      atlas_h = height;
    }
  }
  return !best.empty();
}

bool Pack(std::vector<Chart>& charts,
          double texel,
          int padding,
          int max_size,
          int& atlas_w,
          int& atlas_h) {
  std::vector<std::size_t> order(charts.size());
  std::iota(order.begin(), order.end(), 0);
  // Lying flat (wider than tall), tallest first.
  for (Chart& c : charts)
    if (c.h > c.w) RotateChart(c, texel, padding);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return charts[a].h > charts[b].h || (charts[a].h == charts[b].h && charts[a].w > charts[b].w);
  });
  double total = 0;
  int widest = 1;
  for (const Chart& c : charts) {
    total += static_cast<double>(c.w) * c.h;
    widest = std::max(widest, c.h);  // either orientation may be chosen
  }
  std::vector<Placement> best;
  if (!BestAtlasWidth<Placement>(
          {1.0, 1.03, 1.07, 1.12, 1.2, 1.35}, total, widest, max_size,
          [&](int width, std::vector<Placement>& placed) {
            return Skyline(charts, order, width, placed);
          },
          best, atlas_w, atlas_h))
    return false;
  for (std::size_t i = 0; i < charts.size(); ++i) {
    if (best[i].turned) RotateChart(charts[i], texel, padding);
    charts[i].x = best[i].x;
    charts[i].y = best[i].y;
  }
  return true;
}

// The texels a chart owns in its w x h rectangle (its triangles' texels
// grown by the padding), row-major.
struct ChartMask {
  int w = 0, h = 0;
  std::vector<std::uint8_t> bits;
  bool at(int x, int y) const { return bits[static_cast<std::size_t>(y) * w + x] != 0; }
};

// The mask of a chart turned as RotateChart turns it: texel (x', y') of the
// result is texel (w - 1 - y', x') of the original.
ChartMask Turned(const ChartMask& m) {
  ChartMask r;
  r.w = m.h;
  r.h = m.w;
  r.bits.assign(m.bits.size(), 0);
  for (int y = 0; y < r.h; ++y)
    for (int x = 0; x < r.w; ++x)
      r.bits[static_cast<std::size_t>(y) * r.w + x] = m.at(m.w - 1 - y, x) ? 1 : 0;
  return r;
}

// Per column, the first owned row and one past the last (lo > hi when none).
struct Profile {
  int w = 0;
  std::vector<int> lo, hi;
};
Profile ProfileOf(const ChartMask& m) {
  Profile p;
  p.w = m.w;
  p.lo.assign(m.w, std::numeric_limits<int>::max());
  p.hi.assign(m.w, 0);
  for (int y = 0; y < m.h; ++y)
    for (int x = 0; x < m.w; ++x)
      if (m.at(x, y)) {
        p.lo[x] = std::min(p.lo[x], y);
        p.hi[x] = y + 1;
      }
  return p;
}

// Skyline packing by the charts' column profiles rather than their
// rectangles: a chart sinks into the skyline as far as its own lower outline
// allows, so an L-shaped floor or a front with a notch leaves its empty
// corner to the next chart. Each chart takes whichever of its four turns
// ends lowest (then wastes least below it). Returns the height used and each
// chart's placement and number of quarter turns.
struct ProfilePlacement {
  int x = 0, y = 0, turns = 0;
};
int ProfileSkyline(const std::vector<std::array<Profile, 4>>& profiles,
                   const std::vector<std::size_t>& order,
                   int width,
                   std::vector<ProfilePlacement>& placed) {
  std::vector<int> sky(static_cast<std::size_t>(width), 0);
  placed.assign(profiles.size(), {});
  int top = 0;
  for (std::size_t ci : order) {
    long best_top = std::numeric_limits<long>::max(), best_waste = 0;
    int best_x = -1, best_y = 0, best_turn = 0;
    for (int turn = 0; turn < 4; ++turn) {
      const Profile& p = profiles[ci][turn];
      if (p.w > width) continue;
      for (int x = 0; x + p.w <= width; ++x) {
        int y = 0;
        for (int c = 0; c < p.w; ++c)
          if (p.lo[c] <= p.hi[c]) y = std::max(y, sky[x + c] - p.lo[c]);
        long t = 0, waste = 0;
        for (int c = 0; c < p.w; ++c)
          if (p.lo[c] <= p.hi[c]) {
            t = std::max<long>(t, y + p.hi[c]);
            waste += y + p.lo[c] - sky[x + c];
          }
        if (t < best_top || (t == best_top && waste < best_waste)) {
          best_top = t;
          best_waste = waste;
          best_x = x;
          best_y = y;
          best_turn = turn;
        }
      }
    }
    if (best_x < 0) return std::numeric_limits<int>::max();
    const Profile& p = profiles[ci][best_turn];
    for (int c = 0; c < p.w; ++c)
      if (p.lo[c] <= p.hi[c]) sky[best_x + c] = std::max(sky[best_x + c], best_y + p.hi[c]);
    placed[ci] = {best_x, best_y, best_turn};
    top = std::max<int>(top, static_cast<int>(best_top));
  }
  return top;
}

// Packs the charts by their masks at a few widths near the square root of
// the texels they own; false when none fits within max_size both ways.
bool PackByProfiles(std::vector<Chart>& charts,
                    const std::vector<ChartMask>& masks,
                    double texel,
                    int padding,
                    int max_size,
                    int& atlas_w,
                    int& atlas_h) {
  std::vector<std::array<Profile, 4>> profiles(charts.size());
  double owned = 0;
  int widest = 1;
  for (std::size_t i = 0; i < charts.size(); ++i) {
    ChartMask m = masks[i];
    for (int turn = 0; turn < 4; ++turn) {
      profiles[i][turn] = ProfileOf(m);
      if (turn < 3) m = Turned(m);
    }
    for (std::uint8_t b : masks[i].bits) owned += b;
    widest = std::max(widest, std::min(masks[i].w, masks[i].h));
  }
  // Largest first (by the texels they own), so the small fill the gaps.
  std::vector<std::size_t> order(charts.size());
  std::iota(order.begin(), order.end(), 0);
  std::vector<double> size(charts.size(), 0);
  for (std::size_t i = 0; i < charts.size(); ++i)
    size[i] = static_cast<double>(std::max(masks[i].w, masks[i].h)) * 1e9 +
              static_cast<double>(std::min(masks[i].w, masks[i].h));
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return size[a] > size[b] || (size[a] == size[b] && a < b);
  });
  std::vector<ProfilePlacement> best;
  if (!BestAtlasWidth<ProfilePlacement>(
          {1.0, 1.1, 1.25}, owned, widest, max_size,
          [&](int width, std::vector<ProfilePlacement>& placed) {
            return ProfileSkyline(profiles, order, width, placed);
          },
          best, atlas_w, atlas_h))
    return false;
  for (std::size_t i = 0; i < charts.size(); ++i) {
    for (int t = 0; t < best[i].turns; ++t) RotateChart(charts[i], texel, padding);
    charts[i].x = best[i].x;
    charts[i].y = best[i].y;
  }
  return true;
}

}  // namespace

Status TextureOptions::Validate() const {
  auto bad = [](const std::string& what) { return InvalidArgumentError("texture: " + what); };
  if (!(texel_size >= 0)) return bad("texel_size must be >= 0 m (0 = from the views)");
  if (!(min_texel_size > 0)) return bad("min_texel_size must be > 0 m");
  if (max_atlas_size < 64 || max_atlas_size > 16384)
    return bad("max_atlas_size must be within 64..16384 texels");
  if (!(max_chart_angle_deg > 0 && max_chart_angle_deg < 80))
    return bad("max_chart_angle_deg must be within (0, 80)");
  if (padding < 1 || padding > 16) return bad("padding must be within 1..16 texels");
  if (!(max_view_angle_deg > 0 && max_view_angle_deg < 90))
    return bad("max_view_angle_deg must be within (0, 90)");
  if (!(depth_tolerance > 0)) return bad("depth_tolerance must be > 0 m");
  if (zbuffer_downsample < 1 || zbuffer_downsample > 8)
    return bad("zbuffer_downsample must be within 1..8");
  if (threads < 1) return bad("threads must be >= 1");
  return Status::Ok();
}

std::vector<double> LevelExposure(
    std::size_t views, const std::vector<std::vector<std::pair<std::uint32_t, float>>>& samples) {
  // Unknowns a_v = log gain of view v; for every face seen by views i and j,
  // (a_i + log I_i) - (a_j + log I_j) should vanish. Normal equations of that
  // least-squares problem are a graph Laplacian; the gauge sum(a) = 0 is
  // added as a penalty, and a small ridge keeps views without overlap at 0.
  Eigen::MatrixXd A =
      Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(views), static_cast<Eigen::Index>(views));
  Eigen::VectorXd b = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(views));
  for (const auto& s : samples) {
    for (std::size_t i = 0; i < s.size(); ++i)
      for (std::size_t j = i + 1; j < s.size(); ++j) {
        const auto vi = static_cast<Eigen::Index>(s[i].first);
        const auto vj = static_cast<Eigen::Index>(s[j].first);
        if (vi == vj) continue;
        const double d = std::log(s[i].second) - std::log(s[j].second);
        A(vi, vi) += 1;
        A(vj, vj) += 1;
        A(vi, vj) -= 1;
        A(vj, vi) -= 1;
        b(vi) -= d;
        b(vj) += d;
      }
  }
  A += Eigen::MatrixXd::Constant(A.rows(), A.cols(), 1.0);
  A.diagonal().array() += 1e-3;
  const Eigen::VectorXd a = A.ldlt().solve(b);
  std::vector<double> gains(views, 1.0);
  for (std::size_t v = 0; v < views; ++v) {
    const double g = std::exp(a(static_cast<Eigen::Index>(v)));
    gains[v] = std::isfinite(g) ? std::clamp(g, 0.25, 4.0) : 1.0;
  }
  return gains;
}

Result<TexturedMesh> TextureMesh(const TriangleMesh& mesh,
                                 const std::vector<PosedImage>& views,
                                 const TextureOptions& options,
                                 TextureReport* report) {
  const auto start = Clock::now();
  SOMKB_RETURN_IF_ERROR(options.Validate());
  if (mesh.faces.empty()) return InvalidArgumentError("texture: the mesh has no faces");
  bool any_colour = false;
  for (const auto& v : views) {
    const std::size_t n = static_cast<std::size_t>(v.intrinsics.width) * v.intrinsics.height;
    if (v.depth.size() != n || (!v.rgb.empty() && v.rgb.size() != n))
      return InvalidArgumentError("texture: a view's images do not match its " +
                                  std::to_string(v.intrinsics.width) + "x" +
                                  std::to_string(v.intrinsics.height) + " camera");
    any_colour = any_colour || !v.rgb.empty();
  }
  if (!any_colour)
    return InvalidArgumentError(
        "texture: no view has colour; export the mesh untextured (vertex colours) instead");
  const std::size_t nf = mesh.faces.size();
  const std::size_t nv_views = views.size();
  TextureReport rep;

  // Face geometry.
  std::vector<Eigen::Vector3d> normal(nf), centroid(nf);
  std::vector<double> area(nf);
  for (std::size_t f = 0; f < nf; ++f) {
    const auto& t = mesh.faces[f];
    const Eigen::Vector3d a = mesh.vertices[t[0]].cast<double>();
    const Eigen::Vector3d b = mesh.vertices[t[1]].cast<double>();
    const Eigen::Vector3d c = mesh.vertices[t[2]].cast<double>();
    const Eigen::Vector3d n = (b - a).cross(c - a);
    area[f] = 0.5 * n.norm();
    normal[f] = area[f] > 0 ? Eigen::Vector3d(n.normalized()) : Eigen::Vector3d::UnitZ();
    centroid[f] = (a + b + c) / 3.0;
  }

  // 1. Charts: grow from the largest unassigned face over shared edges while
  // the normal stays in the seed's cone.
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> edge_faces;
  edge_faces.reserve(nf * 2);
  auto edge_key = [](std::uint32_t a, std::uint32_t b) {
    return (static_cast<std::uint64_t>(std::min(a, b)) << 32) | std::max(a, b);
  };
  for (std::size_t f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k)
      edge_faces[edge_key(mesh.faces[f][k], mesh.faces[f][(k + 1) % 3])].push_back(
          static_cast<std::uint32_t>(f));
  std::vector<std::uint32_t> order(nf);
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
    return area[a] > area[b] || (area[a] == area[b] && a < b);
  });
  const double cone = std::cos(options.max_chart_angle_deg * M_PI / 180.0);
  // Charts over the faces flagged in `free` (cleared as they are taken).
  auto grow = [&](std::vector<char>& free) {
    std::vector<Chart> out;
    for (std::uint32_t seed : order) {
      if (!free[seed]) continue;
      Chart c;
      c.normal = normal[seed];
      std::vector<std::uint32_t> stack{seed};
      free[seed] = 0;
      while (!stack.empty()) {
        const std::uint32_t f = stack.back();
        stack.pop_back();
        c.faces.push_back(f);
        for (int k = 0; k < 3; ++k) {
          for (std::uint32_t g :
               edge_faces[edge_key(mesh.faces[f][k], mesh.faces[f][(k + 1) % 3])]) {
            if (!free[g] || normal[g].dot(c.normal) < cone) continue;
            free[g] = 0;
            stack.push_back(g);
          }
        }
      }
      out.push_back(std::move(c));
    }
    return out;
  };
  std::vector<char> all(nf, 1);
  std::vector<Chart> charts = grow(all);
  rep.charts = charts.size();

  // 2. View scores per face: z-buffer of the mesh in each view, agreement
  // with the view's own depth, angle and distance.
  const double max_view_cos = std::cos(options.max_view_angle_deg * M_PI / 180.0);
  std::vector<float> score(nv_views * nf, 0.0f);
  std::vector<float> luminance(nv_views * nf, 0.0f);
  std::vector<float> footprint(nv_views * nf, 0.0f);  // m per pixel at the face
  ParallelFor(nv_views, options.threads, [&](std::size_t vi) {
    const PosedImage& img = views[vi];
    if (img.rgb.empty()) return;
    const CameraIntrinsics& k = img.intrinsics;
    const int ds = options.zbuffer_downsample;
    const int zw = (k.width + ds - 1) / ds, zh = (k.height + ds - 1) / ds;
    std::vector<float> zbuf(static_cast<std::size_t>(zw) * zh,
                            std::numeric_limits<float>::infinity());
    const Eigen::Isometry3d cam_from_world = img.T_world_camera.inverse();
    std::vector<Eigen::Vector3d> pc(mesh.vertices.size());
    for (std::size_t v = 0; v < mesh.vertices.size(); ++v)
      pc[v] = cam_from_world * mesh.vertices[v].cast<double>();
    auto pix = [&](const Eigen::Vector3d& p) {
      return Eigen::Vector2d((k.fx * p.x() / p.z() + k.cx + 0.5) / ds,
                             (k.fy * p.y() / p.z() + k.cy + 0.5) / ds);
    };
    for (const auto& t : mesh.faces) {
      const Eigen::Vector3d &a = pc[t[0]], &b = pc[t[1]], &c = pc[t[2]];
      if (a.z() < 0.1 || b.z() < 0.1 || c.z() < 0.1) continue;
      const Eigen::Vector2d pa = pix(a), pb = pix(b), pcc = pix(c);
      RasteriseUv(pa, pb, pcc, zw, zh, 1e-3, [&](int x, int y, const Eigen::Vector3d& w) {
        // 1/z is linear in screen space.
        const double inv = w.x() / a.z() + w.y() / b.z() + w.z() / c.z();
        const float z = static_cast<float>(1.0 / inv);
        float& cell = zbuf[static_cast<std::size_t>(y) * zw + x];
        cell = std::min(cell, z);
      });
    }
    const Eigen::Vector3d eye = img.T_world_camera.translation();
    for (std::size_t f = 0; f < nf; ++f) {
      const Eigen::Vector3d ray = eye - centroid[f];
      const double dist = ray.norm();
      // Either side: decimation may orient a piece that touched another at a
      // vertex the other way round, and the material is two-sided.
      const double cosine = std::abs(normal[f].dot(ray)) / dist;
      if (cosine < max_view_cos) continue;
      // The centroid and the corners (pulled 15% inward): a large planar
      // triangle is often only partly in a view; the bake falls back to the
      // face's other views texel by texel.
      int visible = 0;
      double first_u = 0, first_r = 0, first_z = 0;
      for (int k3 = -1; k3 < 3; ++k3) {
        const Eigen::Vector3d x =
            k3 < 0 ? centroid[f]
                   : Eigen::Vector3d(0.85 * mesh.vertices[mesh.faces[f][k3]].cast<double>() +
                                     0.15 * centroid[f]);
        const Eigen::Vector3d p = cam_from_world * x;
        if (p.z() < 0.1) continue;
        const double u = k.fx * p.x() / p.z() + k.cx, r = k.fy * p.y() / p.z() + k.cy;
        if (u < 1 || r < 1 || u > k.width - 2 || r > k.height - 2) continue;
        const int zx = static_cast<int>((u + 0.5) / ds), zy = static_cast<int>((r + 0.5) / ds);
        if (zx < 0 || zy < 0 || zx >= zw || zy >= zh) continue;
        // Something of the mesh in front of the point hides it.
        const double slack = 0.01 + 0.01 * p.z();
        if (zbuf[static_cast<std::size_t>(zy) * zw + zx] < p.z() - slack) continue;
        const int iu = static_cast<int>(std::lround(u)), ir = static_cast<int>(std::lround(r));
        const float d = img.depth[static_cast<std::size_t>(ir) * k.width + iu];
        // Something the mesh lacks (a handle too thin for it) hides it.
        if (d > 0 && d < p.z() - options.depth_tolerance) continue;
        if (visible++ == 0) {
          first_u = u;
          first_r = r;
          first_z = p.z();
        }
      }
      if (visible == 0) continue;
      score[vi * nf + f] = static_cast<float>(cosine * cosine / dist * visible / 4.0);
      footprint[vi * nf + f] = static_cast<float>(first_z / k.fx);
      const Eigen::Vector3f col = Sample(img, first_u, first_r);
      luminance[vi * nf + f] = 0.299f * col.x() + 0.587f * col.y() + 0.114f * col.z();
    }
  });

  // 3. One view per face, biased toward its chart's most used view.
  std::vector<std::uint32_t> view_of(nf, kNone);
  for (std::size_t f = 0; f < nf; ++f) {
    float best = 0;
    for (std::size_t v = 0; v < nv_views; ++v)
      if (score[v * nf + f] > best) {
        best = score[v * nf + f];
        view_of[f] = static_cast<std::uint32_t>(v);
      }
  }
  for (const Chart& c : charts) {
    std::unordered_map<std::uint32_t, double> votes;
    for (std::uint32_t f : c.faces)
      if (view_of[f] != kNone) votes[view_of[f]] += area[f];
    if (votes.empty()) continue;
    const std::uint32_t major =
        std::max_element(votes.begin(), votes.end(), [](const auto& a, const auto& b) {
          return a.second < b.second || (a.second == b.second && a.first > b.first);
        })->first;
    for (std::uint32_t f : c.faces)
      if (view_of[f] != kNone && score[major * nf + f] >= 0.6f * score[view_of[f] * nf + f])
        view_of[f] = major;
  }

  // The bake's fallbacks: the face's views by score, its chosen one first.
  std::vector<std::array<std::uint32_t, 4>> candidates(nf);
  for (std::size_t f = 0; f < nf; ++f) {
    auto& c = candidates[f];
    c.fill(kNone);
    if (view_of[f] == kNone) continue;
    c[0] = view_of[f];
    std::vector<std::pair<float, std::uint32_t>> rest;
    for (std::size_t v = 0; v < nv_views; ++v)
      if (v != view_of[f] && score[v * nf + f] > 0)
        rest.push_back({score[v * nf + f], static_cast<std::uint32_t>(v)});
    std::sort(rest.rbegin(), rest.rend());
    for (std::size_t i = 0; i < rest.size() && i < 3; ++i) c[i + 1] = rest[i].second;
  }

  // 4. Exposure levelling from faces seen by several views (their best six).
  rep.gains.assign(nv_views, 1.0);
  if (options.level_exposure && nv_views > 1) {
    std::vector<std::vector<std::pair<std::uint32_t, float>>> samples;
    for (std::size_t f = 0; f < nf; ++f) {
      std::vector<std::pair<float, std::uint32_t>> seen;
      for (std::size_t v = 0; v < nv_views; ++v) {
        const float l = luminance[v * nf + f];
        if (score[v * nf + f] > 0 && l > 8 && l < 245)
          seen.push_back({score[v * nf + f], static_cast<std::uint32_t>(v)});
      }
      if (seen.size() < 2) continue;
      std::sort(seen.rbegin(), seen.rend());
      if (seen.size() > 6) seen.resize(6);
      auto& s = samples.emplace_back();
      for (const auto& [sc, v] : seen) s.push_back({v, luminance[v * nf + f]});
    }
    rep.gains = LevelExposure(nv_views, samples);
  }

  // 5. Texel size: the area-weighted median footprint of the chosen views.
  double texel = options.texel_size;
  if (texel <= 0) {
    std::vector<std::pair<float, double>> fp;
    double total = 0;
    for (std::size_t f = 0; f < nf; ++f)
      if (view_of[f] != kNone) {
        fp.push_back({footprint[view_of[f] * nf + f], area[f]});
        total += area[f];
      }
    std::sort(fp.begin(), fp.end());
    double acc = 0;
    texel = options.min_texel_size;
    for (const auto& [x, a] : fp) {
      acc += a;
      if (acc >= total / 2) {
        texel = x;
        break;
      }
    }
  }
  texel = std::max(texel, options.min_texel_size);

  // 6. Chart maps (orthographic along the seed normal, turned to their
  // smallest bounding rectangles) and the packing; a larger
  // texel when the atlas would exceed its size.
  auto fit = [&](Chart& c) {
    const Eigen::Vector3d u0 = c.normal.unitOrthogonal();
    const Eigen::Vector3d v0 = c.normal.cross(u0);
    std::vector<Eigen::Vector2d> projected;
    projected.reserve(c.faces.size() * 3);
    for (std::uint32_t f : c.faces)
      for (std::uint32_t v : mesh.faces[f]) {
        const Eigen::Vector3d x = mesh.vertices[v].cast<double>();
        projected.emplace_back(x.dot(u0), x.dot(v0));
      }
    // The smallest rectangle around the chart wastes the least atlas.
    const double angle = MinAreaRectangleAngle(projected);
    // A proper rotation keeps every chart's orientation, so no map mirrors.
    c.axis_u = std::cos(angle) * u0 + std::sin(angle) * v0;
    c.axis_v = c.normal.cross(c.axis_u);
    c.min2 = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
    c.max2 = -c.min2;
    for (std::uint32_t f : c.faces)
      for (std::uint32_t v : mesh.faces[f]) {
        const Eigen::Vector3d x = mesh.vertices[v].cast<double>();
        const Eigen::Vector2d q(x.dot(c.axis_u), x.dot(c.axis_v));
        c.min2 = c.min2.cwiseMin(q);
        c.max2 = c.max2.cwiseMax(q);
      }
  };
  for (Chart& c : charts) fit(c);
  const std::vector<Chart> grown = charts;
  // Faces whose map covers a texel centre another face of the chart already
  // covers (a fold seen along the chart's axis) move to charts of their own,
  // at the texel size of this attempt, so the atlas has no overlaps.
  // Rounds in which clashing faces are grown into charts again before the
  // rest become charts of one face each.
  const int regroup_rounds = 6;
  auto split_overlaps = [&](double tx) {
    std::vector<Chart> pending = grown;
    charts.clear();
    for (int round = 0; !pending.empty(); ++round) {
      std::vector<char> clashed(nf, 0);
      bool any = false;
      for (Chart& c : pending) {
        const int w =
            static_cast<int>(std::ceil((c.max2.x() - c.min2.x()) / tx)) + 2 * options.padding;
        const int h =
            static_cast<int>(std::ceil((c.max2.y() - c.min2.y()) / tx)) + 2 * options.padding;
        std::vector<std::uint8_t> owned(static_cast<std::size_t>(w) * h, 0);
        std::vector<std::uint32_t> kept;
        Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
        Eigen::Vector2d hi = -lo;
        for (std::uint32_t f : c.faces) {
          Eigen::Vector2d q[3], p[3];
          for (int k = 0; k < 3; ++k) {
            const Eigen::Vector3d x = mesh.vertices[mesh.faces[f][k]].cast<double>();
            q[k] = Eigen::Vector2d(x.dot(c.axis_u), x.dot(c.axis_v));
            p[k] = Eigen::Vector2d::Constant(options.padding) + (q[k] - c.min2) / tx;
          }
          bool clash = false;
          std::vector<std::size_t> cells;
          RasteriseUv(p[0], p[1], p[2], w, h, -1e-6, [&](int x, int y, const Eigen::Vector3d&) {
            const std::size_t i = static_cast<std::size_t>(y) * w + x;
            clash = clash || owned[i];
            cells.push_back(i);
          });
          // The last rounds leave a clashing face a chart of its own.
          if (clash && round < regroup_rounds) {
            clashed[f] = 1;
            any = true;
            continue;
          }
          if (clash) {
            Chart s1;
            s1.normal = normal[f];
            s1.faces = {f};
            fit(s1);
            charts.push_back(std::move(s1));
            continue;
          }
          for (std::size_t i : cells) owned[i] = 1;
          kept.push_back(f);
          for (const auto& x : q) {
            lo = lo.cwiseMin(x);
            hi = hi.cwiseMax(x);
          }
        }
        // A chart keeps at least its first face (nothing is owned before it).
        // What it lost may shrink its rectangle, by whole texels from its
        // origin so that its texel centres stay where the test found them.
        c.faces.swap(kept);
        c.min2 += ((lo - c.min2) / tx).array().floor().max(0.0).matrix() * tx;
        c.max2 = hi;
        charts.push_back(std::move(c));
      }
      if (!any) break;
      // The faces that clashed make charts of their own, tested again.
      pending = grow(clashed);
      for (Chart& c : pending) fit(c);
    }
  };
  // Each chart's mask at its w x h: the texels its triangles touch (centres
  // inside, and every texel an edge passes through, for slivers), grown by
  // the padding so that charts packed by their masks keep it between them.
  auto mask_charts = [&](double tx) {
    std::vector<ChartMask> masks(charts.size());
    ParallelFor(charts.size(), options.threads, [&](std::size_t ci) {
      const Chart& c = charts[ci];
      ChartMask core;
      core.w = c.w;
      core.h = c.h;
      core.bits.assign(static_cast<std::size_t>(c.w) * c.h, 0);
      auto mark = [&](int x, int y) {
        if (x >= 0 && y >= 0 && x < c.w && y < c.h)
          core.bits[static_cast<std::size_t>(y) * c.w + x] = 1;
      };
      for (std::uint32_t f : c.faces) {
        Eigen::Vector2d p[3];
        for (int k = 0; k < 3; ++k) {
          const Eigen::Vector3d x = mesh.vertices[mesh.faces[f][k]].cast<double>();
          p[k] = Eigen::Vector2d(options.padding + (x.dot(c.axis_u) - c.min2.x()) / tx,
                                 options.padding + (x.dot(c.axis_v) - c.min2.y()) / tx);
        }
        RasteriseUv(p[0], p[1], p[2], c.w, c.h, 1e-3,
                    [&](int x, int y, const Eigen::Vector3d&) { mark(x, y); });
        for (int k = 0; k < 3; ++k) {
          const Eigen::Vector2d a = p[k], b = p[(k + 1) % 3];
          const int steps = 1 + static_cast<int>(std::ceil(4 * (b - a).norm()));
          for (int i = 0; i <= steps; ++i) {
            const Eigen::Vector2d q = a + (b - a) * (static_cast<double>(i) / steps);
            mark(static_cast<int>(std::floor(q.x())), static_cast<int>(std::floor(q.y())));
          }
        }
      }
      ChartMask& m = masks[ci];
      m.w = c.w;
      m.h = c.h;
      m.bits.assign(core.bits.size(), 0);
      const int pad = options.padding;
      for (int y = 0; y < c.h; ++y)
        for (int x = 0; x < c.w; ++x) {
          if (!core.at(x, y)) continue;
          for (int dy = -pad; dy <= pad; ++dy)
            for (int dx = -pad; dx <= pad; ++dx) {
              const int xx = x + dx, yy = y + dy;
              if (xx >= 0 && yy >= 0 && xx < c.w && yy < c.h)
                m.bits[static_cast<std::size_t>(yy) * c.w + xx] = 1;
            }
        }
    });
    return masks;
  };
  int atlas_w = 0, atlas_h = 0;
  for (int attempt = 0;; ++attempt) {
    split_overlaps(texel);
    for (Chart& c : charts) {
      c.w = static_cast<int>(std::ceil((c.max2.x() - c.min2.x()) / texel)) + 2 * options.padding;
      c.h = static_cast<int>(std::ceil((c.max2.y() - c.min2.y()) / texel)) + 2 * options.padding;
    }
    if (!options.pack_by_outline) {
      if (Pack(charts, texel, options.padding, options.max_atlas_size, atlas_w, atlas_h)) break;
    } else {
      const std::vector<ChartMask> masks = mask_charts(texel);
      if (PackByProfiles(charts, masks, texel, options.padding, options.max_atlas_size, atlas_w,
                         atlas_h))
        break;
    }
    if (attempt > 40)
      return ResourceExhaustedError("texture: the charts do not fit a " +
                                    std::to_string(options.max_atlas_size) +
                                    " atlas; raise max_atlas_size or texel_size");
    texel *= 1.1;
  }
  rep.texel_size = texel;
  rep.charts = charts.size();
  double rect_area = 0;
  for (const Chart& c : charts) rect_area += static_cast<double>(c.w) * c.h;
  rep.packing = rect_area / (static_cast<double>(atlas_w) * atlas_h);

  // 7. Split vertices per chart and assign UVs.
  TexturedMesh out;
  out.atlas_width = atlas_w;
  out.atlas_height = atlas_h;
  out.face_chart.resize(nf);
  out.mesh.faces.resize(nf);
  std::vector<Eigen::Vector2d> atlas_pos;  // texel coordinates of each new vertex
  std::vector<std::uint32_t> stamp(mesh.vertices.size(), kNone), local(mesh.vertices.size());
  for (std::uint32_t ci = 0; ci < charts.size(); ++ci) {
    const Chart& c = charts[ci];
    for (std::uint32_t f : c.faces) {
      out.face_chart[f] = ci;
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t v = mesh.faces[f][k];
        if (stamp[v] != ci) {
          stamp[v] = ci;
          local[v] = static_cast<std::uint32_t>(out.mesh.vertices.size());
          out.mesh.vertices.push_back(mesh.vertices[v]);
          const Eigen::Vector3d x = mesh.vertices[v].cast<double>();
          atlas_pos.emplace_back(c.x + options.padding + (x.dot(c.axis_u) - c.min2.x()) / texel,
                                 c.y + options.padding + (x.dot(c.axis_v) - c.min2.y()) / texel);
        }
        out.mesh.faces[f][k] = local[v];
      }
    }
  }
  out.uvs.resize(atlas_pos.size());
  for (std::size_t v = 0; v < atlas_pos.size(); ++v)
    out.uvs[v] = Eigen::Vector2f(static_cast<float>(atlas_pos[v].x() / atlas_w),
                                 static_cast<float>(atlas_pos[v].y() / atlas_h));

  // 8. Bake, chart by chart (charts own disjoint rectangles, so threads never share a texel).
  out.atlas.assign(static_cast<std::size_t>(atlas_w) * atlas_h * 3, 0);
  std::vector<std::uint8_t> filled(static_cast<std::size_t>(atlas_w) * atlas_h, 0);
  std::atomic<std::size_t> without_view{0};
  ParallelFor(charts.size(), options.threads, [&](std::size_t ci) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    double count = 0;
    std::vector<std::uint32_t> unseen;
    std::vector<std::size_t> holes;  // texels no candidate view sees
    for (std::uint32_t f : charts[ci].faces) {
      const std::uint32_t vi = view_of[f];
      if (vi == kNone) {
        unseen.push_back(f);
        continue;
      }
      const auto& t = out.mesh.faces[f];
      const Eigen::Vector3d X[3] = {out.mesh.vertices[t[0]].cast<double>(),
                                    out.mesh.vertices[t[1]].cast<double>(),
                                    out.mesh.vertices[t[2]].cast<double>()};
      RasteriseUv(atlas_pos[t[0]], atlas_pos[t[1]], atlas_pos[t[2]], atlas_w, atlas_h, 1e-3,
                  [&](int x, int y, const Eigen::Vector3d& w) {
                    const Eigen::Vector3d world = w.x() * X[0] + w.y() * X[1] + w.z() * X[2];
                    const std::size_t i = static_cast<std::size_t>(y) * atlas_w + x;
                    for (std::uint32_t cv : candidates[f]) {
                      if (cv == kNone) break;
                      const PosedImage& img = views[cv];
                      const CameraIntrinsics& k = img.intrinsics;
                      const Eigen::Vector3d p = img.T_world_camera.inverse() * world;
                      if (p.z() < 0.1) continue;
                      const double u = k.fx * p.x() / p.z() + k.cx;
                      const double r = k.fy * p.y() / p.z() + k.cy;
                      if (u < 0 || r < 0 || u > k.width - 1 || r > k.height - 1) continue;
                      const float d = img.depth[static_cast<std::size_t>(std::lround(r)) * k.width +
                                                static_cast<std::size_t>(std::lround(u))];
                      if (d > 0 && std::abs(d - p.z()) > options.depth_tolerance) continue;
                      const Eigen::Vector3f col =
                          Sample(img, u, r) * static_cast<float>(rep.gains[cv]);
                      for (int ch = 0; ch < 3; ++ch)
                        out.atlas[i * 3 + ch] =
                            static_cast<std::uint8_t>(std::clamp(col[ch] + 0.5f, 0.0f, 255.0f));
                      filled[i] = 1;
                      sum += col.cast<double>();
                      count += 1;
                      return;
                    }
                    holes.push_back(i);
                  });
    }
    const Eigen::Vector3d mean =
        count > 0 ? Eigen::Vector3d(sum / count) : Eigen::Vector3d::Constant(128.0);
    for (std::size_t i : holes) {
      if (filled[i]) continue;
      for (int ch = 0; ch < 3; ++ch)
        out.atlas[i * 3 + ch] = static_cast<std::uint8_t>(std::clamp(mean[ch] + 0.5, 0.0, 255.0));
      filled[i] = 1;
    }
    for (std::uint32_t f : unseen) {
      const auto& t = out.mesh.faces[f];
      RasteriseUv(atlas_pos[t[0]], atlas_pos[t[1]], atlas_pos[t[2]], atlas_w, atlas_h, 1e-3,
                  [&](int x, int y, const Eigen::Vector3d&) {
                    const std::size_t i = static_cast<std::size_t>(y) * atlas_w + x;
                    for (int ch = 0; ch < 3; ++ch)
                      out.atlas[i * 3 + ch] =
                          static_cast<std::uint8_t>(std::clamp(mean[ch] + 0.5, 0.0, 255.0));
                    filled[i] = 1;
                  });
    }
    without_view += unseen.size();
  });
  rep.faces_without_view = without_view;
  std::size_t covered = 0;
  for (std::uint8_t f : filled) covered += f;
  rep.fill = static_cast<double>(covered) / (static_cast<double>(atlas_w) * atlas_h);
  // Grow the charts into their padding so bilinear filtering at a chart's
  // border reads its own colours, not the background.
  for (int pass = 0; pass < options.padding; ++pass) {
    std::vector<std::uint8_t> next = filled;
    for (int y = 0; y < atlas_h; ++y)
      for (int x = 0; x < atlas_w; ++x) {
        const std::size_t i = static_cast<std::size_t>(y) * atlas_w + x;
        if (filled[i]) continue;
        int acc[3] = {0, 0, 0}, n = 0;
        const int nx[4] = {x - 1, x + 1, x, x}, ny[4] = {y, y, y - 1, y + 1};
        for (int k = 0; k < 4; ++k) {
          if (nx[k] < 0 || ny[k] < 0 || nx[k] >= atlas_w || ny[k] >= atlas_h) continue;
          const std::size_t j = static_cast<std::size_t>(ny[k]) * atlas_w + nx[k];
          if (!filled[j]) continue;
          for (int ch = 0; ch < 3; ++ch) acc[ch] += out.atlas[j * 3 + ch];
          ++n;
        }
        if (n == 0) continue;
        for (int ch = 0; ch < 3; ++ch)
          out.atlas[i * 3 + ch] = static_cast<std::uint8_t>(acc[ch] / n);
        next[i] = 1;
      }
    filled.swap(next);
  }
  // Vertex colours from the atlas (for PLY and viewers without textures).
  out.mesh.colors.resize(out.mesh.vertices.size());
  for (std::size_t v = 0; v < out.mesh.vertices.size(); ++v) {
    const int x = std::clamp(static_cast<int>(atlas_pos[v].x()), 0, atlas_w - 1);
    const int y = std::clamp(static_cast<int>(atlas_pos[v].y()), 0, atlas_h - 1);
    const std::size_t i = (static_cast<std::size_t>(y) * atlas_w + x) * 3;
    out.mesh.colors[v] = {out.atlas[i], out.atlas[i + 1], out.atlas[i + 2]};
  }
  rep.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  if (report) *report = std::move(rep);
  return out;
}

UvCheck CheckUvs(const TexturedMesh& t) {
  UvCheck check;
  const int w = t.atlas_width, h = t.atlas_height;
  if (w <= 0 || h <= 0) return check;
  std::vector<std::int64_t> owner(static_cast<std::size_t>(w) * h, -1);
  std::vector<char> overlapping(t.mesh.faces.size(), 0);
  std::size_t covered = 0;
  for (std::size_t f = 0; f < t.mesh.faces.size(); ++f) {
    const auto& tri = t.mesh.faces[f];
    Eigen::Vector2d p[3];
    for (int k = 0; k < 3; ++k)
      p[k] = Eigen::Vector2d(t.uvs[tri[k]].x() * w, t.uvs[tri[k]].y() * h);
    const double signed_area =
        (p[1] - p[0]).x() * (p[2] - p[0]).y() - (p[1] - p[0]).y() * (p[2] - p[0]).x();
    if (!(signed_area > 0)) ++check.flipped;
    // Interiors only (a margin of 1e-6): neighbours share edges legitimately.
    RasteriseUv(p[0], p[1], p[2], w, h, -1e-6, [&](int x, int y, const Eigen::Vector3d&) {
      std::int64_t& o = owner[static_cast<std::size_t>(y) * w + x];
      if (o < 0) {
        o = static_cast<std::int64_t>(f);
        ++covered;
      } else if (o != static_cast<std::int64_t>(f)) {
        overlapping[f] = 1;
        overlapping[static_cast<std::size_t>(o)] = 1;
      }
    });
  }
  for (char o : overlapping) check.overlapping += o;
  check.fill = static_cast<double>(covered) / (static_cast<double>(w) * h);
  return check;
}

}  // namespace somkb::mapping
