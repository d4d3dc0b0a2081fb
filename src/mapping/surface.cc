// SPDX-License-Identifier: BSD-3-Clause
//
// The surface stage's trimming and repair (plain C++), and the stage as a
// whole. Poisson is in poisson.cc (PCL), decimation in decimate.cc (CGAL).
#include "somkb/mapping/surface.h"

#include <meshoptimizer.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <thread>
#include <unordered_map>

#include "mapping/decimate_internal.h"

namespace somkb::mapping {
namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

// Keeps the faces whose flag is true; returns how many were removed.
std::size_t KeepFaces(TriangleMesh& mesh, const std::vector<char>& keep) {
  std::size_t w = 0;
  for (std::size_t f = 0; f < mesh.faces.size(); ++f)
    if (keep[f]) mesh.faces[w++] = mesh.faces[f];
  const std::size_t removed = mesh.faces.size() - w;
  mesh.faces.resize(w);
  return removed;
}

// Drops vertices no face uses and renumbers the faces.
void CompactVertices(TriangleMesh& mesh) {
  constexpr std::uint32_t kUnused = std::numeric_limits<std::uint32_t>::max();
  std::vector<std::uint32_t> remap(mesh.vertices.size(), kUnused);
  for (const auto& f : mesh.faces)
    for (std::uint32_t v : f) remap[v] = 0;
  std::uint32_t next = 0;
  const bool colours = mesh.colors.size() == mesh.vertices.size();
  for (std::size_t v = 0; v < mesh.vertices.size(); ++v) {
    if (remap[v] == kUnused) continue;
    remap[v] = next;
    mesh.vertices[next] = mesh.vertices[v];
    if (colours) mesh.colors[next] = mesh.colors[v];
    ++next;
  }
  mesh.vertices.resize(next);
  if (colours)
    mesh.colors.resize(next);
  else
    mesh.colors.clear();
  for (auto& f : mesh.faces)
    for (std::uint32_t& v : f) v = remap[v];
}

struct CellKey {
  std::int64_t x, y, z;
  bool operator==(const CellKey& o) const { return x == o.x && y == o.y && z == o.z; }
};
struct CellHash {
  std::size_t operator()(const CellKey& k) const {
    return static_cast<std::size_t>(k.x * 73856093LL ^ k.y * 19349663LL ^ k.z * 83492791LL);
  }
};

}  // namespace

double TriangleMesh::Area() const {
  double a = 0;
  for (const auto& f : faces) {
    const Eigen::Vector3d p0 = vertices[f[0]].cast<double>();
    a +=
        0.5 * (vertices[f[1]].cast<double>() - p0).cross(vertices[f[2]].cast<double>() - p0).norm();
  }
  return a;
}

Eigen::AlignedBox3d TriangleMesh::Bounds() const {
  Eigen::AlignedBox3d box;
  for (const auto& f : faces)
    for (std::uint32_t v : f) box.extend(vertices[v].cast<double>());
  return box;
}

Result<PosedImage> MakePosedImage(const View& view,
                                  const CameraIntrinsics& intrinsics,
                                  const Eigen::Isometry3d& T_world_camera) {
  if (!view.organised())
    return InvalidArgumentError(
        "mesh: view " + view.info.depth_path +
        " is not an organised depth image; carving and texturing need RGB-D frames");
  if (view.width != intrinsics.width || view.height != intrinsics.height)
    return InvalidArgumentError("mesh: view " + view.info.depth_path + " is " +
                                std::to_string(view.width) + "x" + std::to_string(view.height) +
                                " but the camera is " + std::to_string(intrinsics.width) + "x" +
                                std::to_string(intrinsics.height) + "; fix the camera file");
  PosedImage img;
  img.intrinsics = intrinsics;
  img.T_world_camera = T_world_camera;
  img.depth.resize(view.points.size());
  for (std::size_t i = 0; i < view.points.size(); ++i) {
    const float z = view.points[i].z();
    img.depth[i] = std::isfinite(z) && z > 0 ? z : 0.0f;
  }
  if (view.colors.size() == view.points.size()) img.rgb = view.colors;
  return img;
}

Status SurfaceOptions::Validate() const {
  auto bad = [](const std::string& what) { return InvalidArgumentError("mesh: " + what); };
  if (poisson_depth < 5 || poisson_depth > 12)
    return bad("poisson_depth is " + std::to_string(poisson_depth) + ", use 5..12");
  if (!(samples_per_node >= 1.0f && samples_per_node <= 20.0f))
    return bad("samples_per_node must be within 1..20");
  if (!(trim_distance > 0)) return bad("trim_distance must be > 0 m");
  if (!(carve_margin > 0)) return bad("carve_margin must be > 0 m");
  if (target_triangles != 0 && target_triangles < 100)
    return bad("target_triangles is " + std::to_string(target_triangles) +
               "; use at least 100 (or 0 for no decimation)");
  if (threads < 1) return bad("threads must be >= 1");
  if (poisson_solver_divide < 0 || poisson_solver_divide > 12 || poisson_iso_divide < 0 ||
      poisson_iso_divide > 12)
    return bad("poisson_solver_divide and poisson_iso_divide must be within 0..12 (0 = automatic)");
  return Status::Ok();
}

std::vector<float> NearestDistances(const std::vector<Eigen::Vector3f>& queries,
                                    const std::vector<Eigen::Vector3f>& points,
                                    double cell) {
  std::unordered_map<CellKey, std::vector<std::uint32_t>, CellHash> grid;
  grid.reserve(points.size() / 2 + 1);
  const double inv = 1.0 / cell;
  auto key = [&](const Eigen::Vector3f& p) {
    return CellKey{static_cast<std::int64_t>(std::floor(p.x() * inv)),
                   static_cast<std::int64_t>(std::floor(p.y() * inv)),
                   static_cast<std::int64_t>(std::floor(p.z() * inv))};
  };
  for (std::size_t i = 0; i < points.size(); ++i)
    if (points[i].allFinite()) grid[key(points[i])].push_back(static_cast<std::uint32_t>(i));
  std::vector<float> out(queries.size(), std::numeric_limits<float>::infinity());
  const float limit2 = static_cast<float>(cell * cell);
  for (std::size_t q = 0; q < queries.size(); ++q) {
    if (!queries[q].allFinite()) continue;
    const CellKey k = key(queries[q]);
    float best = limit2;
    bool found = false;
    for (std::int64_t dx = -1; dx <= 1; ++dx)
      for (std::int64_t dy = -1; dy <= 1; ++dy)
        for (std::int64_t dz = -1; dz <= 1; ++dz) {
          auto it = grid.find({k.x + dx, k.y + dy, k.z + dz});
          if (it == grid.end()) continue;
          for (std::uint32_t i : it->second) {
            const float d2 = (points[i] - queries[q]).squaredNorm();
            if (d2 <= best) {
              best = d2;
              found = true;
            }
          }
        }
    if (found) out[q] = std::sqrt(best);
  }
  return out;
}

std::size_t TrimByDensity(TriangleMesh& mesh, const PointSet& cloud, double max_distance) {
  const std::vector<float> d = NearestDistances(mesh.vertices, cloud.points, max_distance);
  std::vector<char> keep(mesh.faces.size());
  for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
    const auto& t = mesh.faces[f];
    keep[f] = std::isfinite(d[t[0]]) && std::isfinite(d[t[1]]) && std::isfinite(d[t[2]]);
  }
  const std::size_t removed = KeepFaces(mesh, keep);
  CompactVertices(mesh);
  return removed;
}

std::size_t TrimSeenThrough(TriangleMesh& mesh,
                            const std::vector<PosedImage>& views,
                            double margin,
                            int threads) {
  if (views.empty() || mesh.faces.empty()) return 0;
  const std::size_t nv = mesh.vertices.size();
  // Per vertex: seen through by some view (bit 0), observed by some view (bit 1).
  std::vector<std::atomic<std::uint8_t>> state(nv);
  for (auto& s : state) s.store(0, std::memory_order_relaxed);
  std::atomic<std::size_t> next{0};
  auto work = [&]() {
    for (;;) {
      const std::size_t vi = next.fetch_add(1);
      if (vi >= views.size()) break;
      const PosedImage& img = views[vi];
      const CameraIntrinsics& k = img.intrinsics;
      const Eigen::Isometry3f cam_from_world = img.T_world_camera.inverse().cast<float>();
      const int w = k.width, h = k.height;
      for (std::size_t v = 0; v < nv; ++v) {
        const Eigen::Vector3f p = cam_from_world * mesh.vertices[v];
        if (p.z() <= 0.05f) continue;
        const int u = static_cast<int>(std::lround(k.fx * p.x() / p.z() + k.cx));
        const int r = static_cast<int>(std::lround(k.fy * p.y() / p.z() + k.cy));
        if (u < 1 || r < 1 || u >= w - 1 || r >= h - 1) continue;
        // A 3x3 neighbourhood: seen through only when every reading there is
        // beyond it (depth edges and noise do not carve), observed when any is at it.
        float nearest = std::numeric_limits<float>::infinity();
        bool observed = false;
        int valid = 0;
        for (int dr = -1; dr <= 1; ++dr)
          for (int du = -1; du <= 1; ++du) {
            const float d = img.depth[static_cast<std::size_t>(r + dr) * w + (u + du)];
            if (d <= 0) continue;
            ++valid;
            nearest = std::min(nearest, d);
            observed = observed || std::abs(d - p.z()) < margin;
          }
        std::uint8_t bits = 0;
        if (observed) bits |= 2;
        if (valid >= 5 && !observed && p.z() < nearest - margin) bits |= 1;
        if (bits) state[v].fetch_or(bits, std::memory_order_relaxed);
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  std::vector<char> keep(mesh.faces.size());
  for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
    bool free_space = true;
    for (std::uint32_t v : mesh.faces[f]) free_space = free_space && state[v].load() == 1;
    keep[f] = !free_space;
  }
  const std::size_t removed = KeepFaces(mesh, keep);
  CompactVertices(mesh);
  return removed;
}

std::size_t RemoveSmallComponents(TriangleMesh& mesh, std::size_t min_faces) {
  if (min_faces <= 1 || mesh.faces.empty()) return 0;
  // Union-find over vertices joined by faces: pieces that touch at a vertex
  // count as one, which is what a viewer sees as one piece.
  std::vector<std::uint32_t> parent(mesh.vertices.size());
  std::iota(parent.begin(), parent.end(), 0u);
  auto find = [&](std::uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (const auto& f : mesh.faces) {
    const std::uint32_t a = find(f[0]);
    parent[find(f[1])] = a;
    parent[find(f[2])] = a;
  }
  std::unordered_map<std::uint32_t, std::size_t> count;
  for (const auto& f : mesh.faces) ++count[find(f[0])];
  std::vector<char> keep(mesh.faces.size());
  for (std::size_t f = 0; f < mesh.faces.size(); ++f)
    keep[f] = count[find(mesh.faces[f][0])] >= min_faces;
  const std::size_t removed = KeepFaces(mesh, keep);
  CompactVertices(mesh);
  return removed;
}

std::size_t RepairMesh(TriangleMesh& mesh) {
  const std::size_t nv = mesh.vertices.size();
  std::vector<char> keep(mesh.faces.size(), 1);
  std::unordered_map<CellKey, char, CellHash> seen;  // sorted vertex triple of each kept face
  for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
    auto t = mesh.faces[f];
    if (t[0] >= nv || t[1] >= nv || t[2] >= nv || t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) {
      keep[f] = 0;
      continue;
    }
    const Eigen::Vector3d p0 = mesh.vertices[t[0]].cast<double>();
    const Eigen::Vector3d p1 = mesh.vertices[t[1]].cast<double>();
    const Eigen::Vector3d p2 = mesh.vertices[t[2]].cast<double>();
    const double area2 = (p1 - p0).cross(p2 - p0).norm();
    if (!p0.allFinite() || !p1.allFinite() || !p2.allFinite() || !(area2 > 1e-14)) {
      keep[f] = 0;
      continue;
    }
    std::sort(t.begin(), t.end());
    if (!seen.emplace(CellKey{t[0], t[1], t[2]}, 1).second) keep[f] = 0;
  }
  const std::size_t removed = KeepFaces(mesh, keep);
  CompactVertices(mesh);
  return removed;
}

Status DecimateMesh(TriangleMesh& mesh, std::size_t target_triangles, Decimator how) {
  if (how == Decimator::kCgal) {
    SOMKB_RETURN_IF_ERROR(internal::CollapseEdges(mesh, target_triangles));
    RepairMesh(mesh);
    return Status::Ok();
  }
  if (mesh.faces.size() <= target_triangles) return Status::Ok();
  const std::size_t nv = mesh.vertices.size();
  std::vector<std::uint32_t> indices;
  indices.reserve(mesh.faces.size() * 3);
  for (const auto& f : mesh.faces) {
    for (std::uint32_t v : f) {
      if (v >= nv)
        return InvalidArgumentError("mesh: a face refers to vertex " + std::to_string(v) + " of " +
                                    std::to_string(nv) + "; repair the mesh first");
      indices.push_back(v);
    }
  }
  static_assert(sizeof(Eigen::Vector3f) == 3 * sizeof(float), "positions must be packed");
  std::vector<std::uint32_t> out(indices.size());
  // The target error is the whole extent: the triangle count decides where
  // it stops (or the topology, which meshoptimizer never breaks).
  const std::size_t n =
      meshopt_simplify(out.data(), indices.data(), indices.size(), mesh.vertices.front().data(), nv,
                       sizeof(Eigen::Vector3f), target_triangles * 3, 1.0f, 0, nullptr);
  mesh.faces.resize(n / 3);
  for (std::size_t f = 0; f < n / 3; ++f)
    mesh.faces[f] = {out[3 * f], out[3 * f + 1], out[3 * f + 2]};
  CompactVertices(mesh);
  RepairMesh(mesh);
  return Status::Ok();
}

Result<TriangleMesh> ReconstructSurface(const PointSet& cloud,
                                        const std::vector<PosedImage>& views,
                                        const SurfaceOptions& options,
                                        SurfaceReport* report) {
  SOMKB_RETURN_IF_ERROR(options.Validate());
  SurfaceReport r;
  r.input_points = cloud.size();
  auto t0 = Clock::now();
  SOMKB_ASSIGN_OR_RETURN(
      TriangleMesh mesh,
      PoissonSurface(cloud, options.poisson_depth, options.samples_per_node, options.threads,
                     options.poisson_solver_divide, options.poisson_iso_divide));
  r.poisson_seconds = Seconds(t0);
  r.poisson_triangles = mesh.faces.size();
  t0 = Clock::now();
  r.repaired = RepairMesh(mesh);
  r.density_trimmed = TrimByDensity(mesh, cloud, options.trim_distance);
  r.carved = TrimSeenThrough(mesh, views, options.carve_margin, options.threads);
  r.small_components = RemoveSmallComponents(mesh, options.min_component_faces);
  r.trim_seconds = Seconds(t0);
  if (mesh.faces.empty())
    return FailedPreconditionError("mesh: nothing is left after trimming the Poisson surface (" +
                                   std::to_string(r.poisson_triangles) +
                                   " triangles, none within " +
                                   std::to_string(options.trim_distance) +
                                   " m of the points); check the cloud's scale is metres");
  r.before_decimation = mesh.faces.size();
  t0 = Clock::now();
  if (options.target_triangles > 0 && mesh.faces.size() > options.target_triangles)
    SOMKB_RETURN_IF_ERROR(DecimateMesh(mesh, options.target_triangles, options.decimator));
  r.decimate_seconds = Seconds(t0);
  r.triangles = mesh.faces.size();
  if (report) *report = r;
  return mesh;
}

}  // namespace somkb::mapping
