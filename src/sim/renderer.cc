// SPDX-License-Identifier: BSD-3-Clause
//
// Ray casting of analytic boxes and cylinders through a hand-written BVH.
// Why not CGAL's AABB tree: the scene is a few hundred exact primitives, not
// triangles; intersecting boxes and cylinders analytically gives exact
// normals (needed for the grazing-angle dropout) with no tessellation, the
// tree is built in well under a millisecond (opening episodes rebuild it
// per joint state), and the traversal is a tight float loop. The figure
// driver (tests/bench/mapping) reports the rays per second it reaches.
#include "somkb/sim/renderer.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <thread>
#include <utility>
#include <vector>

#include "sim/random.h"

namespace somkb::sim {

using Eigen::Vector3d;
using Eigen::Vector3f;

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kEps = 1e-6f;
constexpr float kLargeExtent = 2.0f;  // metres: walls, floor, ceiling, long counters

struct Prepared {
  Eigen::Matrix3f world_to_local;  // R^T
  Eigen::Matrix3f local_to_world;  // R
  Vector3f centre;
  Vector3f half;
  bool cylinder = false;
};

struct Node {
  float lo[3];
  float hi[3];
  int first =
      0;  // leaf: first index into order; inner: left child (right = first + 1 is not assumed)
  int second = 0;  // inner: right child
  int count = 0;   // > 0 for leaves
};

struct LocalHit {
  float t = kInf;
  int prim = -1;
  Vector3f local_point;
  Vector3f local_normal;
};

bool IntersectBox(const Prepared& p,
                  const Vector3f& o,
                  const Vector3f& d,
                  float t_max,
                  float* t_out,
                  Vector3f* normal) {
  float tn = -kInf, tf = kInf;
  int axis = -1;
  for (int i = 0; i < 3; ++i) {
    if (std::fabs(d[i]) < 1e-12f) {
      if (std::fabs(o[i]) > p.half[i]) return false;
      continue;
    }
    float inv = 1.0f / d[i];
    float t1 = (-p.half[i] - o[i]) * inv;
    float t2 = (p.half[i] - o[i]) * inv;
    if (t1 > t2) std::swap(t1, t2);
    if (t1 > tn) {
      tn = t1;
      axis = i;
    }
    tf = std::min(tf, t2);
    if (tn > tf) return false;
  }
  if (axis < 0 || tn <= kEps || tn >= t_max) return false;
  *t_out = tn;
  *normal = Vector3f::Zero();
  (*normal)[axis] = d[axis] > 0 ? -1.0f : 1.0f;
  return true;
}

bool IntersectCylinder(const Prepared& p,
                       const Vector3f& o,
                       const Vector3f& d,
                       float t_max,
                       float* t_out,
                       Vector3f* normal) {
  const float r = p.half.x(), h = p.half.z();
  float best = t_max;
  bool hit = false;
  const float a = d.x() * d.x() + d.y() * d.y();
  if (a > 1e-12f) {
    const float b = 2.0f * (o.x() * d.x() + o.y() * d.y());
    const float c = o.x() * o.x() + o.y() * o.y() - r * r;
    const float disc = b * b - 4.0f * a * c;
    if (disc >= 0.0f) {
      const float t = (-b - std::sqrt(disc)) / (2.0f * a);
      if (t > kEps && t < best) {
        const float z = o.z() + t * d.z();
        if (std::fabs(z) <= h) {
          best = t;
          hit = true;
          *normal = Vector3f(o.x() + t * d.x(), o.y() + t * d.y(), 0.0f) / r;
        }
      }
    }
  }
  if (std::fabs(d.z()) > 1e-12f) {
    for (float cap : {-h, h}) {
      const float t = (cap - o.z()) / d.z();
      if (t <= kEps || t >= best) continue;
      const float x = o.x() + t * d.x(), y = o.y() + t * d.y();
      if (x * x + y * y <= r * r) {
        best = t;
        hit = true;
        *normal = Vector3f(0.0f, 0.0f, cap > 0 ? 1.0f : -1.0f);
      }
    }
  }
  if (hit) *t_out = best;
  return hit;
}

float Fract(float x) { return x - std::floor(x); }

}  // namespace

struct SceneRenderer::Impl {
  std::vector<Primitive> primitives;
  std::vector<Prepared> prepared;
  std::vector<int> order;  // BVH leaves index into this
  std::vector<int> large;  // primitives over kLargeExtent, tested before the tree
  std::vector<Node> nodes;
  Vector3f light;

  int Build(int begin, int end, const std::vector<Eigen::AlignedBox3f>& boxes) {
    Node node;
    Eigen::AlignedBox3f bounds, centroids;
    for (int i = begin; i < end; ++i) {
      bounds.extend(boxes[order[i]]);
      centroids.extend(boxes[order[i]].center());
    }
    for (int k = 0; k < 3; ++k) {
      node.lo[k] = bounds.min()[k];
      node.hi[k] = bounds.max()[k];
    }
    const int index = static_cast<int>(nodes.size());
    nodes.push_back(node);
    if (end - begin <= 2) {
      nodes[index].first = begin;
      nodes[index].count = end - begin;
      return index;
    }
    int axis = 0;
    centroids.sizes().maxCoeff(&axis);
    const int mid = (begin + end) / 2;
    std::nth_element(order.begin() + begin, order.begin() + mid, order.begin() + end,
                     [&](int a, int b) {
                       const float ca = boxes[a].center()[axis], cb = boxes[b].center()[axis];
                       return ca < cb || (ca == cb && a < b);
                     });
    const int left = Build(begin, mid, boxes);
    const int right = Build(mid, end, boxes);
    nodes[index].first = left;
    nodes[index].second = right;
    nodes[index].count = 0;
    return index;
  }

  void TestPrimitive(int pi, const Vector3f& o, const Vector3f& d, LocalHit* best) const {
    const Prepared& p = prepared[pi];
    const Vector3f lo = p.world_to_local * (o - p.centre);
    const Vector3f ld = p.world_to_local * d;
    float t;
    Vector3f normal;
    const bool hit = p.cylinder ? IntersectCylinder(p, lo, ld, best->t, &t, &normal)
                                : IntersectBox(p, lo, ld, best->t, &t, &normal);
    if (hit) {
      best->t = t;
      best->prim = pi;
      best->local_point = lo + t * ld;
      best->local_normal = normal;
    }
  }

  // Slab test of a node's box; the entry distance goes to *entry.
  static bool HitsNode(
      const Node& n, const Vector3f& o, const Vector3f& inv, float t_max, float* entry) {
    float tmin = 0.0f, tmax = t_max;
    for (int k = 0; k < 3; ++k) {
      float t1 = (n.lo[k] - o[k]) * inv[k];
      float t2 = (n.hi[k] - o[k]) * inv[k];
      if (t1 > t2) std::swap(t1, t2);
      // NaN (0 * inf) compares false and leaves the interval unchanged.
      if (t1 > tmin) tmin = t1;
      if (t2 < tmax) tmax = t2;
      if (tmin > tmax) return false;
    }
    *entry = tmin;
    return true;
  }

  // Nearest hit, visiting the nearer child first so that far subtrees are
  // culled by the best distance found so far.
  LocalHit Intersect(const Vector3f& o, const Vector3f& d) const {
    LocalHit best;
    // Room-sized surfaces first: every ray inside the room meets one, and
    // that bound culls most of the tree.
    for (int pi : large) TestPrimitive(pi, o, d, &best);
    if (nodes.empty()) return best;
    const Vector3f inv(1.0f / d.x(), 1.0f / d.y(), 1.0f / d.z());
    struct Entry {
      int node;
      float t;
    };
    Entry stack[64];
    int top = 0;
    float t_root;
    if (!HitsNode(nodes[0], o, inv, best.t, &t_root)) return best;
    stack[top++] = {0, t_root};
    while (top > 0) {
      const Entry e = stack[--top];
      if (e.t > best.t) continue;
      const Node& n = nodes[e.node];
      if (n.count > 0) {
        for (int i = n.first; i < n.first + n.count; ++i) TestPrimitive(order[i], o, d, &best);
        continue;
      }
      float tl, tr;
      const bool hl = HitsNode(nodes[n.first], o, inv, best.t, &tl);
      const bool hr = HitsNode(nodes[n.second], o, inv, best.t, &tr);
      if (top + 2 > 64) continue;  // depth is ~2 log2(n): never reached
      if (hl && hr) {
        if (tl <= tr) {
          stack[top++] = {n.second, tr};
          stack[top++] = {n.first, tl};
        } else {
          stack[top++] = {n.first, tl};
          stack[top++] = {n.second, tr};
        }
      } else if (hl) {
        stack[top++] = {n.first, tl};
      } else if (hr) {
        stack[top++] = {n.second, tr};
      }
    }
    return best;
  }

  // Colour of a surface point before lighting.
  Vector3f Albedo(const LocalHit& h) const {
    const Primitive& prim = primitives[h.prim];
    const Material& m = prim.material;
    Vector3f a = m.albedo;
    if (m.pattern == SurfacePattern::kPlain) return a;
    // Two surface coordinates in metres, and the longer extent's one first.
    float u, v, lu, lv;
    const Prepared& p = prepared[h.prim];
    if (p.cylinder && std::fabs(h.local_normal.z()) < 0.5f) {
      u = std::atan2(h.local_point.y(), h.local_point.x()) * p.half.x();
      v = h.local_point.z();
      lu = 3.0f * p.half.x();
      lv = p.half.z();
    } else {
      int axis = 0;
      h.local_normal.cwiseAbs().maxCoeff(&axis);
      const int ia = (axis + 1) % 3, ib = (axis + 2) % 3;
      u = h.local_point[ia];
      v = h.local_point[ib];
      lu = p.half[ia];
      lv = p.half[ib];
    }
    const float s = std::max(m.pattern_scale, 1e-3f);
    switch (m.pattern) {
      case SurfacePattern::kWoodGrain: {
        const float along = lu >= lv ? u : v;
        const float across = lu >= lv ? v : u;
        const float w =
            0.5f + 0.5f * std::sin(6.2831853f *
                                   (across / s + 0.35f * std::sin(1.7f * along + 9.0f * across)));
        return a * (0.80f + 0.20f * w);
      }
      case SurfacePattern::kTiles: {
        const float fu = u / s, fv = v / s;
        const float grout = 0.004f / s;
        if (Fract(fu) < grout || Fract(fv) < grout) return a * 0.6f;
        const uint64_t tile =
            internal::Hash(static_cast<uint64_t>(static_cast<int64_t>(std::floor(fu))),
                           static_cast<uint64_t>(static_cast<int64_t>(std::floor(fv))), h.prim);
        return a * static_cast<float>(0.94 + 0.12 * internal::HashUnit(tile));
      }
      case SurfacePattern::kBrushedMetal: {
        const uint64_t streak = internal::Hash(
            static_cast<uint64_t>(static_cast<int64_t>(std::floor(v / 0.0015f))), h.prim);
        return a * static_cast<float>(0.92 + 0.08 * internal::HashUnit(streak));
      }
      case SurfacePattern::kPlain:
        break;
    }
    return a;
  }
};

Status DepthNoiseModel::Validate() const {
  if (!(sigma_z_coefficient >= 0) || !(baseline > 0) || !(ir_focal > 0) || subpixel < 1) {
    return InvalidArgumentError(
        "depth noise: sigma_z_coefficient must be >= 0, baseline > 0 and subpixel >= 1 (Kinect: "
        "1.4e-3, 0.075, 8)");
  }
  if (!(min_range >= 0) || !(max_range > min_range)) {
    return InvalidArgumentError(
        "depth range: need 0 <= min_range < max_range; pass --max-range > " +
        std::to_string(min_range) + " (Kinect: 4.5 m)");
  }
  if (!(max_incidence_deg > 0) || max_incidence_deg > 90 || !(edge_jump > 0) || !(rgb_sigma >= 0)) {
    return InvalidArgumentError(
        "depth dropout: need 0 < max_incidence_deg <= 90, edge_jump > 0 and rgb_sigma >= 0 "
        "(defaults 78, 0.04, 1.5)");
  }
  return Status::Ok();
}

SceneRenderer::SceneRenderer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
SceneRenderer::~SceneRenderer() = default;

const std::vector<Primitive>& SceneRenderer::primitives() const { return impl_->primitives; }

Result<std::unique_ptr<SceneRenderer>> SceneRenderer::Create(std::vector<Primitive> primitives,
                                                             const Eigen::Vector3d& light) {
  auto impl = std::make_unique<Impl>();
  const int n = static_cast<int>(primitives.size());
  std::vector<Eigen::AlignedBox3f> boxes(n);
  impl->prepared.resize(n);
  for (int i = 0; i < n; ++i) {
    const Primitive& p = primitives[i];
    if (!(p.half_extents.minCoeff() > 0) || !p.half_extents.allFinite()) {
      return InvalidArgumentError("primitive " + std::to_string(i) + " (object " +
                                  std::to_string(p.object) +
                                  ") has a non-positive size; every half extent must be > 0");
    }
    Prepared& q = impl->prepared[i];
    q.local_to_world = p.pose.rotation().cast<float>();
    q.world_to_local = q.local_to_world.transpose();
    q.centre = p.pose.translation().cast<float>();
    q.half = p.half_extents.cast<float>();
    q.cylinder = p.shape == PrimitiveShape::kCylinder;
    // World box of the primitive: |R| * half around the centre.
    Vector3f ext = q.local_to_world.cwiseAbs() * q.half;
    boxes[i] = Eigen::AlignedBox3f(q.centre - ext, q.centre + ext);
  }
  for (int i = 0; i < n; ++i) {
    (boxes[i].sizes().maxCoeff() > kLargeExtent ? impl->large : impl->order).push_back(i);
  }
  if (!impl->order.empty()) impl->Build(0, static_cast<int>(impl->order.size()), boxes);
  impl->primitives = std::move(primitives);
  impl->light = light.cast<float>();
  return std::unique_ptr<SceneRenderer>(new SceneRenderer(std::move(impl)));
}

RayHit SceneRenderer::Cast(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction) const {
  RayHit out;
  LocalHit h = impl_->Intersect(origin.cast<float>(), direction.cast<float>());
  if (h.prim < 0) return out;
  out.t = h.t;
  out.primitive = h.prim;
  Vector3d n =
      (impl_->prepared[h.prim].local_to_world * h.local_normal).cast<double>().normalized();
  if (n.dot(direction) > 0) n = -n;
  out.normal = n;
  return out;
}

RenderedFrame SceneRenderer::Render(const Eigen::Isometry3d& camera_in_world,
                                    const CameraIntrinsics& in,
                                    const DepthNoiseModel& noise,
                                    uint64_t seed,
                                    int threads) const {
  RenderedFrame f;
  f.width = in.width;
  f.height = in.height;
  const size_t pixels = static_cast<size_t>(in.width) * in.height;
  f.rgb.assign(pixels * 3, 0);
  f.depth.assign(pixels, 0.0f);
  f.true_depth.assign(pixels, 0.0f);
  f.object.assign(pixels, -1);
  f.rays = pixels;
  std::vector<uint8_t> readable(pixels, 0);  // depth possible before edge and noise handling

  const Eigen::Matrix3f rot = camera_in_world.rotation().cast<float>();
  const Vector3f eye = camera_in_world.translation().cast<float>();
  const float cos_max =
      static_cast<float>(std::cos(noise.max_incidence_deg * 3.14159265358979 / 180.0));
  const Impl& im = *impl_;

  auto shade_rows = [&](int first_row) {
    for (int v = first_row; v < in.height; v += threads) {
      for (int u = 0; u < in.width; ++u) {
        const size_t idx = static_cast<size_t>(v) * in.width + u;
        const Vector3f dir_cam(static_cast<float>((u - in.cx) / in.fx),
                               static_cast<float>((v - in.cy) / in.fy), 1.0f);
        const Vector3f dir = rot * dir_cam;
        const LocalHit h = im.Intersect(eye, dir);
        if (h.prim < 0) continue;
        const Prepared& p = im.prepared[h.prim];
        const Primitive& prim = im.primitives[h.prim];
        Vector3f n = (p.local_to_world * h.local_normal).normalized();
        const Vector3f dn = dir.normalized();
        if (n.dot(dn) > 0) n = -n;
        const Vector3f point = eye + h.t * dir;
        Vector3f to_light = im.light - point;
        const float dist2 = to_light.squaredNorm();
        to_light /= std::sqrt(dist2);
        const float ndl = std::max(0.0f, n.dot(to_light));
        const float falloff = std::min(1.0f, 6.0f / (dist2 + 1.0f));
        Vector3f colour = im.Albedo(h) * (0.30f + 0.75f * ndl * falloff);
        if (prim.material.specular) {
          // Polished metal: a dim diffuse part, a sharp highlight and a
          // reflection of the bright ceiling when the normal faces up.
          const Vector3f refl = dn - 2.0f * dn.dot(n) * n;
          const float spec = std::pow(std::max(0.0f, refl.dot(to_light)), 24.0f);
          colour = prim.material.albedo * (0.35f + 0.35f * ndl) +
                   Vector3f::Constant(0.7f * spec + 0.15f * std::max(0.0f, refl.z()));
        }
        for (int c = 0; c < 3; ++c) {
          double value = std::sqrt(std::clamp(static_cast<double>(colour[c]), 0.0, 1.0)) * 255.0;
          if (noise.enabled && noise.rgb_sigma > 0) {
            value += noise.rgb_sigma * internal::HashGauss(internal::Hash(seed, idx, 11 + c),
                                                           internal::Hash(seed, idx, 21 + c));
          }
          f.rgb[idx * 3 + c] = static_cast<uint8_t>(std::clamp(std::lround(value), 0L, 255L));
        }
        const float z = h.t;  // dir_cam.z == 1, so t is the camera z
        f.true_depth[idx] = z;
        f.object[idx] = prim.object;
        const float incidence = std::fabs(n.dot(dn));
        readable[idx] = !prim.material.specular && z >= noise.min_range && z <= noise.max_range &&
                        (!noise.enabled || incidence >= cos_max);
      }
    }
  };
  threads = std::clamp(threads, 1, 64);
  if (threads == 1) {
    shade_rows(0);
  } else {
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t) pool.emplace_back(shade_rows, t);
    for (auto& t : pool) t.join();
  }

  // Depth: edge dropout against the 4-neighbourhood, then disparity noise
  // and quantisation (see DepthNoiseModel).
  const double fb = noise.ir_focal * noise.baseline;
  const double sigma_total = noise.sigma_z_coefficient * fb;  // disparity px
  const double sigma_quant = (1.0 / noise.subpixel) / std::sqrt(12.0);
  const double sigma_d = sigma_total > sigma_quant
                             ? std::sqrt(sigma_total * sigma_total - sigma_quant * sigma_quant)
                             : 0.0;
  for (int v = 0; v < in.height; ++v) {
    for (int u = 0; u < in.width; ++u) {
      const size_t idx = static_cast<size_t>(v) * in.width + u;
      if (!readable[idx]) continue;
      const double z = f.true_depth[idx];
      if (noise.enabled) {
        bool edge = false;
        const int du[] = {1, -1, 0, 0}, dv[] = {0, 0, 1, -1};
        for (int k = 0; k < 4 && !edge; ++k) {
          const int uu = u + du[k], vv = v + dv[k];
          if (uu < 0 || vv < 0 || uu >= in.width || vv >= in.height) continue;
          const double zn = f.true_depth[static_cast<size_t>(vv) * in.width + uu];
          edge = zn <= 0 || std::fabs(zn - z) > noise.edge_jump * std::min(z, zn);
        }
        if (edge) continue;
        double d = fb / z + sigma_d * internal::HashGauss(internal::Hash(seed, idx, 31),
                                                          internal::Hash(seed, idx, 32));
        d = std::round(d * noise.subpixel) / noise.subpixel;
        if (d <= 0) continue;
        const double zq = fb / d;
        if (zq < noise.min_range || zq > noise.max_range) continue;
        f.depth[idx] = static_cast<float>(zq);
      } else {
        f.depth[idx] = static_cast<float>(z);
      }
    }
  }
  return f;
}

Eigen::Isometry3d LookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
  Vector3d z = (target - eye).normalized();
  Vector3d x = z.cross(Vector3d::UnitZ());
  if (x.norm() < 1e-9) x = Vector3d::UnitX();
  x.normalize();
  const Vector3d y = z.cross(x);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear().col(0) = x;
  pose.linear().col(1) = y;
  pose.linear().col(2) = z;
  pose.translation() = eye;
  return pose;
}

}  // namespace somkb::sim
