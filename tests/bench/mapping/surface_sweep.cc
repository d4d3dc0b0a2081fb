// SPDX-License-Identifier: BSD-3-Clause
//
// The surface stage's steps timed on one oriented cloud (an import's
// cloud.ply) at the settings given, wall and CPU seconds of each: Poisson,
// trimming by density, decimation; with the mesh's distance to the cloud
// (mean and 95th percentile of its vertices' nearest points) as a quick
// accuracy check. For tuning the stage between runs of mesh_figures, which
// measures against the truth.
//
// Usage: surface_sweep CLOUD.ply [--depth D] [--spn S] [--solver-divide D] [--iso-divide D]
//                      [--triangles N (0 = no decimation)] [--decimator meshopt|cgal] [--threads T]
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "somkb/mapping/mesh_export.h"
#include "somkb/mapping/surface.h"

using namespace somkb;           // NOLINT: a driver
using namespace somkb::mapping;  // NOLINT

namespace {

using Clock = std::chrono::steady_clock;
double Since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}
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

// Mean and 95th percentile (mm) of the vertices' distances to the cloud,
// counting those within 2 cm.
std::pair<double, double> ToCloud(const TriangleMesh& m, const PointSet& cloud) {
  std::vector<float> d = NearestDistances(m.vertices, cloud.points, 0.02);
  d.erase(std::remove_if(d.begin(), d.end(), [](float x) { return !std::isfinite(x); }), d.end());
  if (d.empty()) return {0, 0};
  std::sort(d.begin(), d.end());
  double mean = 0;
  for (float x : d) mean += x;
  return {1000 * mean / static_cast<double>(d.size()), 1000 * d[d.size() * 95 / 100]};
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr,
                 "usage: surface_sweep CLOUD.ply [--depth D] [--spn S] [--solver-divide D] "
                 "[--iso-divide D] [--triangles N] [--decimator meshopt|cgal] [--threads T]\n");
    return 2;
  }
  SurfaceOptions o;
  for (int i = 2; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--depth")
      o.poisson_depth = std::stoi(argv[i + 1]);
    else if (a == "--triangles")
      o.target_triangles = std::stoul(argv[i + 1]);
    else if (a == "--threads")
      o.threads = std::stoi(argv[i + 1]);
    else if (a == "--spn")
      o.samples_per_node = std::stof(argv[i + 1]);
    else if (a == "--solver-divide")
      o.poisson_solver_divide = std::stoi(argv[i + 1]);
    else if (a == "--iso-divide")
      o.poisson_iso_divide = std::stoi(argv[i + 1]);
    else if (a == "--decimator")
      o.decimator =
          std::string(argv[i + 1]) == "cgal" ? Decimator::kCgal : Decimator::kMeshoptimizer;
    else {
      std::fprintf(stderr, "surface_sweep: unknown option %s\n", a.c_str());
      return 2;
    }
  }
  auto cloud = ReadPointCloud(argv[1]);
  if (!cloud.ok()) {
    std::fprintf(stderr, "surface_sweep: %s\n", cloud.status().message().c_str());
    return 1;
  }
  auto t = Clock::now();
  double c = CpuSeconds();
  auto mesh = PoissonSurface(*cloud, o.poisson_depth, o.samples_per_node, o.threads,
                             o.poisson_solver_divide, o.poisson_iso_divide);
  if (!mesh.ok()) {
    std::fprintf(stderr, "surface_sweep: %s\n", mesh.status().message().c_str());
    return 1;
  }
  std::printf("%-28s %9s %9s %10s %9s %9s\n", "step", "wall s", "CPU s", "triangles", "mean mm",
              "95th mm");
  std::printf("%-28s %9.2f %9.2f %10zu\n", "poisson", Since(t), CpuSeconds() - c,
              mesh->faces.size());
  t = Clock::now();
  c = CpuSeconds();
  RepairMesh(*mesh);
  TrimByDensity(*mesh, *cloud, o.trim_distance);
  RemoveSmallComponents(*mesh, o.min_component_faces);
  const auto trimmed = ToCloud(*mesh, *cloud);
  std::printf("%-28s %9.2f %9.2f %10zu %9.2f %9.2f\n", "trim (density, components)", Since(t),
              CpuSeconds() - c, mesh->faces.size(), trimmed.first, trimmed.second);
  if (o.target_triangles == 0) {
    std::printf("peak RSS %.0f MB, %zu points\n", PeakMb(), cloud->size());
    return 0;
  }
  t = Clock::now();
  c = CpuSeconds();
  if (auto st = DecimateMesh(*mesh, o.target_triangles, o.decimator); !st.ok()) {
    std::fprintf(stderr, "surface_sweep: %s\n", st.message().c_str());
    return 1;
  }
  const auto decimated = ToCloud(*mesh, *cloud);
  std::printf("%-28s %9.2f %9.2f %10zu %9.2f %9.2f\n", "decimate", Since(t), CpuSeconds() - c,
              mesh->faces.size(), decimated.first, decimated.second);
  std::printf("peak RSS %.0f MB, %zu points\n", PeakMb(), cloud->size());
  return 0;
}
