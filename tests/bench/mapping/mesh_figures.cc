// SPDX-License-Identifier: BSD-3-Clause
//
// Figures of the mesh stage (issue 18), one table: on a simulated kitchen
// sweep (truth = the simulator's primitives), after registration by the
// import, our surface (Poisson, trimmed, decimated) and texture against the
// peer PCL Poisson depth 9 untrimmed on the same merged points, same run.
//
// Usage: mesh_figures [--frames N] [--work DIR] [--smoke] [--depth D] [--triangles N]
//                     [--reuse] [--no-peer] [--cgal] [--outline-pack]
//   --smoke: a 12-frame 320x240 capture, for ctest (figures are not goals then;
//   the peer is our untrimmed Poisson at the smoke depth).
//   --reuse: take DIR/capture and DIR/import (cloud.ply, trajectory.txt) of an
//   earlier run instead of simulating and registering again (registration is
//   most of a run's time and none of the mesh stage's), so that two builds of
//   the mesh stage are compared on the same merged points and poses.
//   --no-peer: leave the peer's Poisson out (a quicker run while tuning).
//   --cgal: CGAL's edge collapse instead of meshoptimizer's (the previous
//   decimation, for a before/after in one binary); --outline-pack: the charts
//   packed by their outlines instead of their rectangles (TextureOptions).
// The views' colour is changed by a per-view exposure gain in [0.8, 1.2]
// (deterministic) before texturing, so levelling has something to undo.
#include <sys/resource.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "somkb/mapping/capture.h"
#include "somkb/mapping/import.h"
#include "somkb/mapping/mesh_export.h"
#include "somkb/mapping/preprocess.h"
#include "somkb/mapping/surface.h"
#include "somkb/mapping/texture.h"
#include "somkb/sim/kitchen_model.h"
#include "somkb/sim/renderer.h"
#include "somkb/sim/simulator.h"

namespace fs = std::filesystem;
using namespace somkb;           // NOLINT: a driver
using namespace somkb::mapping;  // NOLINT

namespace {

// --cgal, --outline-pack: the other decimation and atlas packing, to compare.
bool g_cgal = false, g_outline_pack = false;

using Clock = std::chrono::steady_clock;
double Since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}
// CPU seconds of the whole process (all threads): on a shared machine the
// wall time of a step depends on the load, its CPU time much less.
double CpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}
double PeakMb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss / 1024.0;
}

// The point of the nearest primitive's surface closest to p.
Eigen::Vector3d ClosestOnTruth(const std::vector<sim::Primitive>& prims, const Eigen::Vector3d& p) {
  double best = std::numeric_limits<double>::infinity();
  Eigen::Vector3d closest = p;
  for (const auto& s : prims) {
    const Eigen::Vector3d q = s.pose.inverse() * p;
    const Eigen::Vector3d h = s.half_extents;
    Eigen::Vector3d c;
    if (s.shape == sim::PrimitiveShape::kBox) {
      c = q.cwiseMax(-h).cwiseMin(h);
      if (c == q) {  // inside: onto the nearest face
        int i = 0;
        (h - q.cwiseAbs()).minCoeff(&i);
        c[i] = q[i] < 0 ? -h[i] : h[i];
      }
    } else {
      const double r = std::hypot(q.x(), q.y()), rad = h.x();
      const Eigen::Vector2d dir =
          r > 1e-12 ? Eigen::Vector2d(q.x() / r, q.y() / r) : Eigen::Vector2d(1, 0);
      c = Eigen::Vector3d(q.x(), q.y(), std::clamp(q.z(), -h.z(), h.z()));
      if (r > rad) c.head<2>() = dir * rad;
      if (r <= rad && std::abs(q.z()) <= h.z()) {  // inside: the nearer of side and cap
        if (rad - r < h.z() - std::abs(q.z()))
          c.head<2>() = dir * rad;
        else
          c.z() = q.z() < 0 ? -h.z() : h.z();
      }
    }
    const double d = (c - q).norm();
    if (d < best) {
      best = d;
      closest = s.pose * c;
    }
  }
  return closest;
}

double DistanceToTruth(const std::vector<sim::Primitive>& prims, const Eigen::Vector3d& p) {
  return (ClosestOnTruth(prims, p) - p).norm();
}

std::vector<Eigen::Vector3d> Samples(const TriangleMesh& m, double spacing) {
  std::vector<Eigen::Vector3d> out;
  for (const auto& f : m.faces) {
    const Eigen::Vector3d a = m.vertices[f[0]].cast<double>(), b = m.vertices[f[1]].cast<double>(),
                          c = m.vertices[f[2]].cast<double>();
    const double area = 0.5 * (b - a).cross(c - a).norm();
    const int n = std::max(1, static_cast<int>(std::ceil(std::sqrt(2 * area) / spacing)));
    for (int i = 0; i < n; ++i)
      for (int j = 0; i + j < n; ++j)
        out.push_back(a + (i + 1.0 / 3) / n * (b - a) + (j + 1.0 / 3) / n * (c - a));
  }
  return out;
}

struct Accuracy {
  double mean = 0, p95 = 0;
};
Accuracy MeshToTruth(const TriangleMesh& m,
                     const Eigen::Isometry3d& T_truth_map,
                     const std::vector<sim::Primitive>& prims) {
  std::vector<double> d;
  for (const auto& p : Samples(m, 0.02)) d.push_back(DistanceToTruth(prims, T_truth_map * p));
  if (d.empty()) return {};
  std::sort(d.begin(), d.end());
  Accuracy a;
  for (double x : d) a.mean += x;
  a.mean /= static_cast<double>(d.size());
  a.p95 = d[d.size() * 95 / 100];
  return a;
}

// The rigid map -> truth alignment that fits the mesh best (ICP of its
// samples onto the primitives from `start`, pairs within 5 cm): the error
// left after it is the map's own inconsistency, not its frame's offset.
Eigen::Isometry3d BestFit(const TriangleMesh& m,
                          const Eigen::Isometry3d& start,
                          const std::vector<sim::Primitive>& prims) {
  std::vector<Eigen::Vector3d> s = Samples(m, 0.02);
  const std::size_t stride = std::max<std::size_t>(1, s.size() / 20000);
  Eigen::Isometry3d T = start;
  for (int it = 0; it < 8; ++it) {
    std::vector<Eigen::Vector3d> from, to;
    for (std::size_t i = 0; i < s.size(); i += stride) {
      const Eigen::Vector3d x = T * s[i];
      const Eigen::Vector3d y = ClosestOnTruth(prims, x);
      if ((x - y).norm() > 0.05) continue;
      from.push_back(x);
      to.push_back(y);
    }
    if (from.size() < 10) break;
    Eigen::Matrix3Xd A(3, from.size()), B(3, from.size());
    for (std::size_t i = 0; i < from.size(); ++i) {
      A.col(static_cast<Eigen::Index>(i)) = from[i];
      B.col(static_cast<Eigen::Index>(i)) = to[i];
    }
    Eigen::Isometry3d delta(Eigen::umeyama(A, B, false));
    T = delta * T;
  }
  return T;
}

// Area fraction of faces whose centroid is farther than 2 cm from every input point.
double InventedFraction(const TriangleMesh& m, const PointSet& cloud) {
  std::vector<Eigen::Vector3f> c;
  for (const auto& f : m.faces)
    c.push_back((m.vertices[f[0]] + m.vertices[f[1]] + m.vertices[f[2]]) / 3);
  const auto d = NearestDistances(c, cloud.points, 0.02);
  double inv = 0, all = 0;
  for (std::size_t i = 0; i < m.faces.size(); ++i) {
    const auto& f = m.faces[i];
    const double a =
        0.5 *
        (m.vertices[f[1]] - m.vertices[f[0]]).cross(m.vertices[f[2]] - m.vertices[f[0]]).norm();
    all += a;
    if (!std::isfinite(d[i])) inv += a;
  }
  return all > 0 ? inv / all : 0;
}

// Fraction of the truth surface the views saw (truth depth where the sensor
// had a reading) within 1 cm of the mesh.
double Coverage(const TriangleMesh& m,
                const Eigen::Isometry3d& T_truth_map,
                const std::vector<Eigen::Vector3f>& seen_truth) {
  std::vector<Eigen::Vector3f> dense;
  for (const auto& p : Samples(m, 0.004)) dense.push_back((T_truth_map * p).cast<float>());
  const auto d = NearestDistances(seen_truth, dense, 0.01);
  std::size_t ok = 0;
  for (float x : d) ok += std::isfinite(x);
  return seen_truth.empty() ? 0 : static_cast<double>(ok) / seen_truth.size();
}

// Our surface stage step by step (to measure before decimation), then
// optionally texture and export; accuracy figures against the truth.
struct OursRun {
  TriangleMesh mesh;
  TriangleMesh untrimmed;  // Poisson's own, when asked for
  std::size_t input_points = 0, poisson_tris = 0, trimmed_faces = 0, carved = 0;
  double poisson_s = 0, trim_s = 0, decimate_s = 0, texture_s = 0, export_s = 0, stage_s = 0;
  double poisson_cpu = 0, trim_cpu = 0, decimate_cpu = 0, texture_cpu = 0, export_cpu = 0,
         stage_cpu = 0;
  Accuracy dec, trim;
  double cov_dec = 0, cov_trim = 0, inv_dec = 0, inv_trim = 0;
  TexturedMesh textured;
  TextureReport trep;
  UvCheck uv;
  std::string glb;
};

bool RunOurs(const PointSet& cloud,
             const std::vector<PosedImage>& views,
             int depth,
             std::size_t triangles,
             const Eigen::Isometry3d& T_truth_map,
             const sim::Kitchen& kitchen,
             const std::vector<Eigen::Vector3f>& seen_truth,
             bool texture,
             const std::string& out_dir,
             OursRun& r,
             bool keep_untrimmed = false) {
  const Decimator decimator = g_cgal ? Decimator::kCgal : Decimator::kMeshoptimizer;
  SurfaceOptions sopt;
  sopt.poisson_depth = depth;
  sopt.target_triangles = triangles;
  r.input_points = cloud.size();
  auto t = Clock::now();
  double c = CpuSeconds();
  auto mesh = PoissonSurface(cloud, depth, sopt.samples_per_node, sopt.threads,
                             sopt.poisson_solver_divide, sopt.poisson_iso_divide);
  if (!mesh.ok()) {
    std::fprintf(stderr, "poisson: %s\n", mesh.status().message().c_str());
    return false;
  }
  r.poisson_s = Since(t);
  r.poisson_cpu = CpuSeconds() - c;
  r.poisson_tris = mesh->faces.size();
  if (keep_untrimmed) r.untrimmed = *mesh;
  t = Clock::now();
  c = CpuSeconds();
  RepairMesh(*mesh);
  TrimByDensity(*mesh, cloud, sopt.trim_distance);
  r.carved = TrimSeenThrough(*mesh, views, sopt.carve_margin, sopt.threads);
  RemoveSmallComponents(*mesh, sopt.min_component_faces);
  r.trim_s = Since(t);
  r.trim_cpu = CpuSeconds() - c;
  r.trimmed_faces = mesh->faces.size();
  r.trim = MeshToTruth(*mesh, T_truth_map, kitchen.primitives);
  r.cov_trim = Coverage(*mesh, T_truth_map, seen_truth);
  r.inv_trim = InventedFraction(*mesh, cloud);
  t = Clock::now();
  c = CpuSeconds();
  if (auto st = DecimateMesh(*mesh, triangles, decimator); !st.ok()) {
    std::fprintf(stderr, "decimate: %s\n", st.message().c_str());
    return false;
  }
  r.decimate_s = Since(t);
  r.decimate_cpu = CpuSeconds() - c;
  r.dec = MeshToTruth(*mesh, T_truth_map, kitchen.primitives);
  r.cov_dec = Coverage(*mesh, T_truth_map, seen_truth);
  r.inv_dec = InventedFraction(*mesh, cloud);
  r.mesh = std::move(*mesh);
  if (texture) {
    t = Clock::now();
    c = CpuSeconds();
    TextureOptions topt;
    if (g_outline_pack) topt.pack_by_outline = true;
    auto textured = TextureMesh(r.mesh, views, topt, &r.trep);
    if (!textured.ok()) {
      std::fprintf(stderr, "texture: %s\n", textured.status().message().c_str());
      return false;
    }
    r.texture_s = Since(t);
    r.texture_cpu = CpuSeconds() - c;
    t = Clock::now();
    c = CpuSeconds();
    auto files = WriteMeshFiles(*textured, out_dir, "mesh");
    if (!files.ok()) {
      std::fprintf(stderr, "export: %s\n", files.status().message().c_str());
      return false;
    }
    r.export_s = Since(t);
    r.export_cpu = CpuSeconds() - c;
    r.glb = files->glb;
    r.uv = CheckUvs(*textured);
    r.textured = std::move(*textured);
  }
  r.stage_s = r.poisson_s + r.trim_s + r.decimate_s + r.texture_s + r.export_s;
  r.stage_cpu = r.poisson_cpu + r.trim_cpu + r.decimate_cpu + r.texture_cpu + r.export_cpu;
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  int frames = 60, depth = 9;
  std::size_t triangles = 60000;
  bool smoke = false, reuse = false, peer_run = true;
  std::string work = (fs::temp_directory_path() / "somkb_mesh_figures").string();
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "mesh_figures: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--frames")
      frames = std::stoi(next());
    else if (a == "--work")
      work = next();
    else if (a == "--depth")
      depth = std::stoi(next());
    else if (a == "--triangles")
      triangles = std::stoul(next());
    else if (a == "--smoke")
      smoke = true;
    else if (a == "--reuse")
      reuse = true;
    else if (a == "--no-peer")
      peer_run = false;
    else if (a == "--cgal")
      g_cgal = true;
    else if (a == "--outline-pack")
      g_outline_pack = true;
    else {
      std::fprintf(
          stderr,
          "usage: mesh_figures [--frames N] [--work DIR] [--depth D] [--triangles N] [--smoke] "
          "[--reuse] [--no-peer] [--cgal] [--outline-pack]\n");
      return 2;
    }
  }
  if (smoke) {
    frames = 12;
    depth = 8;
    triangles = 20000;
  }
  const fs::path capture = fs::path(work) / "capture";
  sim::SimulatorOptions so;
  so.out = capture.string();
  so.frames = frames;
  so.interactions = 0;
  so.overwrite = true;
  if (smoke) {
    so.intrinsics.width = 320;
    so.intrinsics.height = 240;
    so.intrinsics.fx = so.intrinsics.fy = 262.5;
    so.intrinsics.cx = 159.5;
    so.intrinsics.cy = 119.5;
  }
  ImportOptions io;
  io.interpret = false;
  io.out_dir = (fs::path(work) / "import").string();
  ImportReport registered;
  double register_s = 0;
  if (!reuse) {
    std::fprintf(stderr, "simulating %d frames into %s\n", frames, capture.c_str());
    if (auto s = sim::SimulateCapture(so); !s.ok()) {
      std::fprintf(stderr, "simulate: %s\n", s.status().message().c_str());
      return 1;
    }
    // Registration (the import without interpretation), its merged cloud.
    auto t = Clock::now();
    auto report = ImportCapture(capture.string(), io);
    if (!report.ok()) {
      std::fprintf(stderr, "import: %s\n", report.status().message().c_str());
      return 1;
    }
    register_s = Since(t);
    registered = std::move(*report);
  }
  auto kitchen = sim::GenerateKitchen(so.kitchen);
  if (!kitchen.ok()) return 1;
  auto cloud = ReadPointCloud((fs::path(io.out_dir) / "cloud.ply").string());
  if (!cloud.ok()) {
    std::fprintf(stderr, "mesh_figures: %s\n", cloud.status().message().c_str());
    return 1;
  }
  auto cap = Capture::Open(capture.string());
  if (!cap.ok()) {
    std::fprintf(stderr, "mesh_figures: %s\n", cap.status().message().c_str());
    return 1;
  }
  if (reuse) {
    // The earlier import's poses, one per view of the capture in its order.
    const std::string traj = (fs::path(io.out_dir) / "trajectory.txt").string();
    auto poses = ReadTumTrajectory(traj);
    if (!poses.ok() || poses->size() != cap->size()) {
      std::fprintf(stderr,
                   "mesh_figures --reuse: %s does not hold one pose per view of %s (%s); run "
                   "once without --reuse\n",
                   traj.c_str(), capture.c_str(),
                   poses.ok() ? (std::to_string(poses->size()) + " poses, " +
                                 std::to_string(cap->size()) + " views")
                                    .c_str()
                              : poses.status().message().c_str());
      return 1;
    }
    for (std::size_t i = 0; i < cap->size(); ++i) {
      if (!cap->frames()[i].truth ||
          std::abs((*poses)[i].timestamp - cap->frames()[i].timestamp) > 1e-3) {
        std::fprintf(stderr, "mesh_figures --reuse: view %zu of %s has no truth or no pose\n", i,
                     capture.c_str());
        return 1;
      }
      registered.frames.push_back(cap->frames()[i]);
      registered.poses.push_back((*poses)[i].pose);
    }
  }
  const ImportReport* report = &registered;
  const std::size_t n = report->poses.size();

  // Map -> truth alignment: the mean of truth_i * estimate_i^-1 over the
  // views (the map's frame is the first odometry pose, not the truth's). The
  // camera centres alone do not fix the rotation: a head sweep turns about
  // nearly fixed points.
  Eigen::Vector3d mean_t = Eigen::Vector3d::Zero();
  Eigen::Vector4d mean_q = Eigen::Vector4d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Isometry3d d = *report->frames[i].truth * report->poses[i].inverse();
    mean_t += d.translation();
    Eigen::Vector4d q = Eigen::Quaterniond(d.linear()).coeffs();
    if (q.dot(mean_q) < 0) q = -q;
    mean_q += q;
  }
  Eigen::Isometry3d T_truth_map = Eigen::Isometry3d::Identity();
  T_truth_map.linear() = Eigen::Quaterniond(mean_q.normalized()).toRotationMatrix();
  T_truth_map.translation() = mean_t / static_cast<double>(n);

  // Each view's pose error in that frame: a rotation error turns its points
  // by the error times their distance (0.4 deg at 2.5 m is 17 mm).
  std::vector<double> rot_err, pos_err;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Isometry3d e =
        (T_truth_map * report->poses[i]).inverse() * *report->frames[i].truth;
    rot_err.push_back(Eigen::AngleAxisd(e.linear()).angle() * 180 / M_PI);
    pos_err.push_back(e.translation().norm() * 1000);
  }
  std::sort(rot_err.begin(), rot_err.end());
  std::sort(pos_err.begin(), pos_err.end());

  // Views at the registered poses, with exposure changes; the truth they saw.
  auto t = Clock::now();
  std::vector<PosedImage> views;
  std::vector<Eigen::Vector3f> seen_truth;
  auto renderer = sim::SceneRenderer::Create(kitchen->primitives, kitchen->light);
  if (!renderer.ok()) return 1;
  sim::DepthNoiseModel exact;
  exact.enabled = false;
  for (std::size_t i = 0; i < n; ++i) {
    auto v = cap->LoadView(i);
    if (!v.ok()) return 1;
    auto img = MakePosedImage(*v, cap->intrinsics(), report->poses[i]);
    if (!img.ok()) return 1;
    const float gain = 0.8f + 0.4f * static_cast<float>((i * 7919) % 101) / 100.0f;
    for (auto& c : img->rgb)
      for (auto& ch : c) ch = static_cast<std::uint8_t>(std::min(255.0f, ch * gain + 0.5f));
    if (i % 3 == 0) {
      const auto& k = cap->intrinsics();
      const Eigen::Isometry3d pose = *report->frames[i].truth;
      const sim::RenderedFrame f = (*renderer)->Render(pose, k, exact, 1, 2);
      for (int r = 0; r < k.height; r += 4)
        for (int u = 0; u < k.width; u += 4) {
          const std::size_t j = static_cast<std::size_t>(r) * k.width + u;
          if (img->depth[j] <= 0 || f.true_depth[j] <= 0) continue;
          const double z = f.true_depth[j];
          seen_truth.push_back(
              (pose * Eigen::Vector3d((u - k.cx) * z / k.fx, (r - k.cy) * z / k.fy, z))
                  .cast<float>());
        }
    }
    views.push_back(std::move(*img));
  }
  const double views_s = Since(t);

  // Ours, step by step, at the registered poses (textured and written).
  OursRun ours;
  if (!RunOurs(*cloud, views, depth, triangles, T_truth_map, *kitchen, seen_truth, true,
               (fs::path(work) / "mesh").string(), ours, smoke))
    return 1;
  const double ours_peak = PeakMb();
  // The same mesh in the truth frame that fits it best: what remains is the
  // map's own inconsistency (views registered against each other), not the
  // choice of frame.
  const Eigen::Isometry3d T_fit = BestFit(ours.mesh, T_truth_map, kitchen->primitives);
  const Accuracy a_fit = MeshToTruth(ours.mesh, T_fit, kitchen->primitives);
  const double cov_fit = Coverage(ours.mesh, T_fit, seen_truth);
  const Eigen::Isometry3d fit_delta = T_fit * T_truth_map.inverse();

  // Ours at the truth poses (the same views merged and carved where the
  // simulator put the camera): what the mesh stage alone costs in accuracy,
  // apart from the registration's error.
  OursRun at_truth;
  {
    PointSet merged;
    std::vector<PosedImage> tviews;
    PreprocessOptions pre = io.preprocess;
    pre.features = false;
    for (std::size_t i = 0; i < n; ++i) {
      auto v = cap->LoadView(i);
      if (!v.ok()) return 1;
      const Eigen::Isometry3d pose = *report->frames[i].truth;
      auto img = MakePosedImage(*v, cap->intrinsics(), pose);
      auto pv = Preprocess(*v, pre);
      if (!img.ok() || !pv.ok()) return 1;
      const Eigen::Matrix3f r = pose.linear().cast<float>();
      const Eigen::Vector3f tr = pose.translation().cast<float>();
      for (std::size_t k = 0; k < pv->fine.size(); ++k) {
        merged.points.push_back(r * pv->fine.points[k] + tr);
        merged.normals.push_back(r * pv->fine.normals[k]);
      }
      tviews.push_back(std::move(*img));
    }
    merged = VoxelDownsample(merged, io.merge_voxel);
    if (!RunOurs(merged, tviews, depth, triangles, Eigen::Isometry3d::Identity(), *kitchen,
                 seen_truth, false, "", at_truth))
      return 1;
  }

  // The peer: PCL Poisson depth 9, untrimmed, same points. The smoke run
  // takes our own untrimmed Poisson at its depth instead (a Poisson of its
  // own took a third of the smoke run).
  const int peer_depth = smoke ? depth : 9;
  t = Clock::now();
  auto peer = smoke      ? Result<TriangleMesh>(std::move(ours.untrimmed))
              : peer_run ? PoissonSurface(*cloud, peer_depth, 1.0f, 2)
                         : Result<TriangleMesh>(TriangleMesh{});
  const double peer_s = smoke ? ours.poisson_s : Since(t);
  if (!peer.ok()) return 1;
  const Accuracy a_peer = MeshToTruth(*peer, T_truth_map, kitchen->primitives);
  const double peer_cov = Coverage(*peer, T_truth_map, seen_truth);
  const double peer_inv = InventedFraction(*peer, *cloud);

  std::printf(
      "mesh figures: %zu frames %dx%d simulated kitchen (seed %llu), %zu merged points, "
      "registration %.1f s%s (ATE %.1f mm; per view in the mean frame: rotation median %.2f max "
      "%.2f deg, position median %.1f max %.1f mm), views loaded in %.1f s\n",
      n, cap->intrinsics().width, cap->intrinsics().height,
      static_cast<unsigned long long>(so.kitchen.seed), cloud->size(), register_s,
      reuse ? " (reused from an earlier run)" : "", report->ate_rmse * 1000, rot_err[n / 2],
      rot_err.back(), pos_err[n / 2], pos_err.back(), views_s);
  const auto& o = ours;
  const auto& tp = at_truth;
  std::printf("%-34s %14s %14s %14s %14s\n", "figure", "ours", "ours undecim.", "ours, true pose",
              peer_run ? ("PCL Poisson d" + std::to_string(peer_depth)).c_str() : "(peer not run)");
  std::printf("%-34s %14.2f %14s %14.2f %14.2f\n", "time, mesh stage (s)", o.stage_s, "-",
              tp.stage_s, peer_s);
  std::printf("%-34s %14.2f %14s %14.2f\n", "  poisson (s)", o.poisson_s, "", tp.poisson_s);
  std::printf("%-34s %14.2f %14s %14.2f\n", "  trim (s)", o.trim_s, "", tp.trim_s);
  std::printf("%-34s %14.2f %14s %14.2f\n", "  decimate (s)", o.decimate_s, "", tp.decimate_s);
  std::printf("%-34s %14.2f\n", "  texture (s)", o.texture_s);
  std::printf("%-34s %14.2f\n", "  export glb/obj/ply (s)", o.export_s);
  std::printf("%-34s %14.2f %14s %14.2f\n", "CPU, mesh stage (s, all threads)", o.stage_cpu, "-",
              tp.stage_cpu);
  std::printf("%-34s %14.2f %14s %14.2f\n", "  poisson (s)", o.poisson_cpu, "", tp.poisson_cpu);
  std::printf("%-34s %14.2f %14s %14.2f\n", "  trim (s)", o.trim_cpu, "", tp.trim_cpu);
  std::printf("%-34s %14.2f %14s %14.2f\n", "  decimate (s)", o.decimate_cpu, "", tp.decimate_cpu);
  std::printf("%-34s %14.2f\n", "  texture (s)", o.texture_cpu);
  std::printf("%-34s %14.2f\n", "  export glb/obj/ply (s)", o.export_cpu);
  std::printf("%-34s %14.0f\n", "peak RSS, process so far (MB)", ours_peak);
  std::printf("%-34s %14zu %14zu %14zu %14zu\n", "input points", cloud->size(), cloud->size(),
              tp.input_points, cloud->size());
  std::printf("%-34s %14zu %14zu %14zu %14zu\n", "triangles", o.mesh.faces.size(), o.trimmed_faces,
              tp.mesh.faces.size(), peer->faces.size());
  std::printf("%-34s %14.2f %14.2f %14.2f %14.2f\n", "mesh->truth mean (mm)", o.dec.mean * 1000,
              o.trim.mean * 1000, tp.dec.mean * 1000, a_peer.mean * 1000);
  std::printf("%-34s %14.2f %14.2f %14.2f %14.2f\n", "mesh->truth 95th pct (mm)", o.dec.p95 * 1000,
              o.trim.p95 * 1000, tp.dec.p95 * 1000, a_peer.p95 * 1000);
  std::printf("%-34s %14.1f %14.1f %14.1f %14.1f\n", "seen truth within 1 cm (%)", 100 * o.cov_dec,
              100 * o.cov_trim, 100 * tp.cov_dec, 100 * peer_cov);
  std::printf("%-34s %14.2f %14s %14s %14s\n", "  best-fit frame: mean (mm)", a_fit.mean * 1000, "",
              "", "");
  std::printf("%-34s %14.2f\n", "  best-fit frame: 95th pct (mm)", a_fit.p95 * 1000);
  std::printf("%-34s %14.1f\n", "  best-fit frame: within 1 cm (%)", 100 * cov_fit);
  std::printf("%-34s %7.2f/%6.2f\n", "  best-fit frame moved (deg/mm)",
              Eigen::AngleAxisd(fit_delta.linear()).angle() * 180 / M_PI,
              fit_delta.translation().norm() * 1000);
  std::printf("%-34s %14.2f %14.2f %14.2f %14.2f\n", "invented area, >2 cm from points (%)",
              100 * o.inv_dec, 100 * o.inv_trim, 100 * tp.inv_dec, 100 * peer_inv);
  std::printf("%-34s %14zu %14s %14zu\n", "faces carved as seen through", o.carved, "", tp.carved);
  std::printf(
      "%-34s %14s\n", "atlas (texels)",
      (std::to_string(o.textured.atlas_width) + "x" + std::to_string(o.textured.atlas_height))
          .c_str());
  std::printf("%-34s %14.1f\n", "atlas fill (%)", 100 * o.uv.fill);
  std::printf("%-34s %14.1f\n", "  chart rectangles' share (%)", 100 * o.trep.packing);
  std::printf("%-34s %14.2f\n", "texel (mm)", o.trep.texel_size * 1000);
  std::printf("%-34s %14zu\n", "charts", o.trep.charts);
  std::printf("%-34s %14zu\n", "flipped / overlapping UV tris", o.uv.flipped + o.uv.overlapping);
  std::printf("%-34s %14zu\n", "faces without a view", o.trep.faces_without_view);
  std::printf("poisson triangles before trimming: %zu; glb: %s\n", o.poisson_tris, o.glb.c_str());
  return 0;
}
