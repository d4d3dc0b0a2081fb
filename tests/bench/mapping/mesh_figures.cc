// SPDX-License-Identifier: BSD-3-Clause
//
// Figures of the mesh stage (issue 18), one table: on a simulated kitchen
// sweep (truth = the simulator's primitives), after registration by the
// import, our surface (Poisson, trimmed, decimated) and texture against the
// peer PCL Poisson depth 9 untrimmed on the same merged points, same run.
//
// Usage: mesh_figures [--frames N] [--work DIR] [--smoke] [--depth D] [--triangles N]
//   --smoke: a 12-frame 320x240 capture, for ctest (figures are not goals then).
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
#include "somkb/mapping/surface.h"
#include "somkb/mapping/texture.h"
#include "somkb/sim/kitchen_model.h"
#include "somkb/sim/renderer.h"
#include "somkb/sim/simulator.h"

namespace fs = std::filesystem;
using namespace somkb;           // NOLINT: a driver
using namespace somkb::mapping;  // NOLINT

namespace {

using Clock = std::chrono::steady_clock;
double Since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}
double PeakMb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss / 1024.0;
}

// Unsigned distance from p to the nearest primitive's surface.
double DistanceToTruth(const std::vector<sim::Primitive>& prims, const Eigen::Vector3d& p) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& s : prims) {
    const Eigen::Vector3d q = s.pose.inverse() * p;
    const Eigen::Vector3d h = s.half_extents;
    double d;
    if (s.shape == sim::PrimitiveShape::kBox) {
      const Eigen::Vector3d a = q.cwiseAbs();
      const Eigen::Vector3d out = (a - h).cwiseMax(0.0);
      d = out.squaredNorm() > 0 ? out.norm() : (h - a).minCoeff();
    } else {
      const double dr = std::hypot(q.x(), q.y()) - h.x(), dz = std::abs(q.z()) - h.z();
      d = (dr > 0 || dz > 0) ? std::hypot(std::max(dr, 0.0), std::max(dz, 0.0))
                             : std::min(-dr, -dz);
    }
    best = std::min(best, d);
  }
  return best;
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

}  // namespace

int main(int argc, char** argv) {
  int frames = 60, depth = 9;
  std::size_t triangles = 60000;
  bool smoke = false;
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
    else {
      std::fprintf(
          stderr,
          "usage: mesh_figures [--frames N] [--work DIR] [--depth D] [--triangles N] [--smoke]\n");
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
  std::fprintf(stderr, "simulating %d frames into %s\n", frames, capture.c_str());
  if (auto s = sim::SimulateCapture(so); !s.ok()) {
    std::fprintf(stderr, "simulate: %s\n", s.status().message().c_str());
    return 1;
  }
  auto kitchen = sim::GenerateKitchen(so.kitchen);
  if (!kitchen.ok()) return 1;

  // Registration (the import without interpretation), its merged cloud.
  ImportOptions io;
  io.interpret = false;
  io.out_dir = (fs::path(work) / "import").string();
  auto t = Clock::now();
  auto report = ImportCapture(capture.string(), io);
  if (!report.ok()) {
    std::fprintf(stderr, "import: %s\n", report.status().message().c_str());
    return 1;
  }
  const double register_s = Since(t);
  auto cloud = ReadPointCloud((fs::path(io.out_dir) / "cloud.ply").string());
  if (!cloud.ok()) return 1;
  auto cap = Capture::Open(capture.string());
  if (!cap.ok()) return 1;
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

  // Views at the registered poses, with exposure changes; the truth they saw.
  t = Clock::now();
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

  // Ours, step by step (the steps of ReconstructSurface, to measure before decimation).
  SurfaceOptions sopt;
  sopt.poisson_depth = depth;
  sopt.target_triangles = triangles;
  t = Clock::now();
  auto mesh = PoissonSurface(*cloud, depth, sopt.samples_per_node, sopt.threads);
  if (!mesh.ok()) {
    std::fprintf(stderr, "poisson: %s\n", mesh.status().message().c_str());
    return 1;
  }
  const double poisson_s = Since(t);
  const std::size_t poisson_tris = mesh->faces.size();
  t = Clock::now();
  RepairMesh(*mesh);
  TrimByDensity(*mesh, *cloud, sopt.trim_distance);
  const std::size_t carved = TrimSeenThrough(*mesh, views, sopt.carve_margin, sopt.threads);
  RemoveSmallComponents(*mesh, sopt.min_component_faces);
  const double trim_s = Since(t);
  const TriangleMesh trimmed = *mesh;
  t = Clock::now();
  if (auto st = DecimateMesh(*mesh, triangles); !st.ok()) {
    std::fprintf(stderr, "decimate: %s\n", st.message().c_str());
    return 1;
  }
  const double decimate_s = Since(t);
  t = Clock::now();
  TextureReport trep;
  auto textured = TextureMesh(*mesh, views, TextureOptions{}, &trep);
  if (!textured.ok()) {
    std::fprintf(stderr, "texture: %s\n", textured.status().message().c_str());
    return 1;
  }
  const double texture_s = Since(t);
  t = Clock::now();
  auto files = WriteMeshFiles(*textured, (fs::path(work) / "mesh").string(), "mesh");
  if (!files.ok()) {
    std::fprintf(stderr, "export: %s\n", files.status().message().c_str());
    return 1;
  }
  const double export_s = Since(t);
  const double ours_peak = PeakMb();
  const UvCheck uv = CheckUvs(*textured);

  // The peer: PCL Poisson depth 9, untrimmed, same points.
  t = Clock::now();
  auto peer = PoissonSurface(*cloud, 9, 1.0f, 2);
  const double peer_s = Since(t);
  if (!peer.ok()) return 1;

  const Accuracy a_dec = MeshToTruth(*mesh, T_truth_map, kitchen->primitives);
  const Accuracy a_trim = MeshToTruth(trimmed, T_truth_map, kitchen->primitives);
  const Accuracy a_peer = MeshToTruth(*peer, T_truth_map, kitchen->primitives);
  const double stage_s = poisson_s + trim_s + decimate_s + texture_s + export_s;

  std::printf(
      "mesh figures: %zu frames %dx%d simulated kitchen (seed %llu), %zu merged points, "
      "registration %.1f s (ATE %.1f mm), views loaded in %.1f s\n",
      n, cap->intrinsics().width, cap->intrinsics().height,
      static_cast<unsigned long long>(so.kitchen.seed), cloud->size(), register_s,
      report->ate_rmse * 1000, views_s);
  std::printf("%-34s %16s %16s %16s\n", "figure", "ours", "ours (undecim.)", "PCL Poisson d9");
  std::printf("%-34s %16.2f %16s %16.2f\n", "time, mesh stage (s)", stage_s, "-", peer_s);
  std::printf("%-34s %16.2f %16s %16s\n", "  poisson (s)", poisson_s, "", "");
  std::printf("%-34s %16.2f %16s %16s\n", "  trim (s)", trim_s, "", "");
  std::printf("%-34s %16.2f %16s %16s\n", "  decimate (s)", decimate_s, "", "");
  std::printf("%-34s %16.2f %16s %16s\n", "  texture (s)", texture_s, "", "");
  std::printf("%-34s %16.2f %16s %16s\n", "  export glb/obj/ply (s)", export_s, "", "");
  std::printf("%-34s %16.0f %16s %16s\n", "peak RSS, process so far (MB)", ours_peak, "", "");
  std::printf("%-34s %16zu %16zu %16zu\n", "triangles", mesh->faces.size(), trimmed.faces.size(),
              peer->faces.size());
  std::printf("%-34s %16.2f %16.2f %16.2f\n", "mesh->truth mean (mm)", a_dec.mean * 1000,
              a_trim.mean * 1000, a_peer.mean * 1000);
  std::printf("%-34s %16.2f %16.2f %16.2f\n", "mesh->truth 95th pct (mm)", a_dec.p95 * 1000,
              a_trim.p95 * 1000, a_peer.p95 * 1000);
  std::printf("%-34s %16.1f %16.1f %16.1f\n", "seen truth within 1 cm (%)",
              100 * Coverage(*mesh, T_truth_map, seen_truth),
              100 * Coverage(trimmed, T_truth_map, seen_truth),
              100 * Coverage(*peer, T_truth_map, seen_truth));
  std::printf("%-34s %16.2f %16.2f %16.2f\n", "invented area, >2 cm from points (%)",
              100 * InventedFraction(*mesh, *cloud), 100 * InventedFraction(trimmed, *cloud),
              100 * InventedFraction(*peer, *cloud));
  std::printf("%-34s %16zu %16s %16s\n", "faces carved as seen through", carved, "", "");
  std::printf("%-34s %16s %16s %16s\n", "atlas (texels)",
              (std::to_string(textured->atlas_width) + "x" + std::to_string(textured->atlas_height))
                  .c_str(),
              "", "-");
  std::printf("%-34s %16.1f %16s %16s\n", "atlas fill (%)", 100 * uv.fill, "", "-");
  std::printf("%-34s %16.2f %16s %16s\n", "texel (mm)", trep.texel_size * 1000, "", "-");
  std::printf("%-34s %16zu %16s %16s\n", "charts", trep.charts, "", "-");
  std::printf("%-34s %16zu %16s %16s\n", "flipped / overlapping UV tris",
              uv.flipped + uv.overlapping, "", "-");
  std::printf("%-34s %16zu %16s %16s\n", "faces without a view", trep.faces_without_view, "", "-");
  std::printf("poisson triangles before trimming: %zu; glb: %s\n", poisson_tris,
              files->glb.c_str());
  return 0;
}
