// SPDX-License-Identifier: BSD-3-Clause
//
// Figures of the kitchen capture simulator (issue 6): render time per frame
// and for the whole sequence, bytes per frame, rays per second; and the
// peer, CGAL's AABB tree over the same scene as triangles, casting the same
// rays on one thread, with its rate and the ratio. Figures are printed,
// never asserted.
//
//   sim_render_bench [--frames 60] [--width 640] [--threads 2] [--peer-frames 3] [--seed 1]
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Simple_cartesian.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "somkb/sim/simulator.h"

namespace {

using somkb::mapping::CameraIntrinsics;
using somkb::sim::Primitive;
using somkb::sim::PrimitiveShape;

using K = CGAL::Simple_cartesian<double>;
using Triangle = K::Triangle_3;
using TriIterator = std::vector<Triangle>::const_iterator;
using TriPrimitive = CGAL::AABB_triangle_primitive<K, TriIterator>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<K, TriPrimitive>>;

double Now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// CPU seconds of this thread: steadier than wall time on a shared machine.
double ThreadCpu() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

// The scene as triangles: 12 per box, 4 * 24 per cylinder.
std::vector<Triangle> Triangulate(const std::vector<Primitive>& prims) {
  std::vector<Triangle> tris;
  auto P = [](const Eigen::Vector3d& v) { return K::Point_3(v.x(), v.y(), v.z()); };
  for (const Primitive& p : prims) {
    const Eigen::Vector3d h = p.half_extents;
    if (p.shape == PrimitiveShape::kBox) {
      Eigen::Vector3d c[8];
      for (int i = 0; i < 8; ++i)
        c[i] = p.pose * Eigen::Vector3d(i & 1 ? h.x() : -h.x(), i & 2 ? h.y() : -h.y(),
                                        i & 4 ? h.z() : -h.z());
      const int faces[6][4] = {{0, 1, 3, 2}, {4, 5, 7, 6}, {0, 1, 5, 4},
                               {2, 3, 7, 6}, {0, 2, 6, 4}, {1, 3, 7, 5}};
      for (const auto& f : faces) {
        tris.emplace_back(P(c[f[0]]), P(c[f[1]]), P(c[f[2]]));
        tris.emplace_back(P(c[f[0]]), P(c[f[2]]), P(c[f[3]]));
      }
    } else {
      const int n = 24;
      for (int i = 0; i < n; ++i) {
        const double a0 = 2 * M_PI * i / n, a1 = 2 * M_PI * (i + 1) / n;
        const Eigen::Vector3d b0 =
            p.pose * Eigen::Vector3d(h.x() * std::cos(a0), h.x() * std::sin(a0), -h.z());
        const Eigen::Vector3d b1 =
            p.pose * Eigen::Vector3d(h.x() * std::cos(a1), h.x() * std::sin(a1), -h.z());
        const Eigen::Vector3d t0 = b0 + p.pose.rotation() * Eigen::Vector3d(0, 0, 2 * h.z());
        const Eigen::Vector3d t1 = b1 + p.pose.rotation() * Eigen::Vector3d(0, 0, 2 * h.z());
        const Eigen::Vector3d bc = p.pose * Eigen::Vector3d(0, 0, -h.z()),
                              tc = p.pose * Eigen::Vector3d(0, 0, h.z());
        tris.emplace_back(P(b0), P(b1), P(t1));
        tris.emplace_back(P(b0), P(t1), P(t0));
        tris.emplace_back(P(bc), P(b0), P(b1));
        tris.emplace_back(P(tc), P(t0), P(t1));
      }
    }
  }
  return tris;
}

int Arg(int argc, char** argv, const char* name, int fallback) {
  for (int i = 1; i + 1 < argc; ++i)
    if (std::strcmp(argv[i], name) == 0) return std::atoi(argv[i + 1]);
  return fallback;
}

}  // namespace

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  using namespace somkb::sim;
  const int frames = Arg(argc, argv, "--frames", 60);
  const int width = Arg(argc, argv, "--width", 640);
  const int threads = Arg(argc, argv, "--threads", 2);
  const int peer_frames = Arg(argc, argv, "--peer-frames", 3);
  const int seed = Arg(argc, argv, "--seed", 1);

  SimulatorOptions o;
  o.kitchen.seed = static_cast<uint64_t>(seed);
  o.frames = frames;
  o.threads = threads;
  o.intrinsics.width = width;
  o.intrinsics.height = width * 3 / 4;
  o.intrinsics.fx = o.intrinsics.fy = 525.0 * width / 640.0;
  o.intrinsics.cx = (width - 1) / 2.0;
  o.intrinsics.cy = (o.intrinsics.height - 1) / 2.0;
  const fs::path out =
      fs::temp_directory_path() / ("somkb_sim_bench_" + std::to_string(::getpid()));
  o.out = out.string();
  o.overwrite = true;

  auto kitchen = GenerateKitchen(o.kitchen);
  if (!kitchen.ok()) {
    std::fprintf(stderr, "sim_render_bench: %s\n", kitchen.status().ToString().c_str());
    return 2;
  }
  double t = Now();
  auto renderer = SceneRenderer::Create(kitchen->primitives, kitchen->light);
  const double bvh_build = Now() - t;
  if (!renderer.ok()) return 2;
  const auto path = MakeCameraPath(*kitchen, o);
  std::printf(
      "sim_render_bench: seed %d, %d frames %dx%d, %d threads, %zu primitives, %zu objects\n", seed,
      frames, o.intrinsics.width, o.intrinsics.height, threads, kitchen->primitives.size(),
      kitchen->objects.size());

  // Rendering alone, the whole sequence.
  std::vector<double> per_frame;
  uint64_t rays = 0;
  const double t_all = Now();
  for (size_t i = 0; i < path.size(); ++i) {
    t = Now();
    RenderedFrame f =
        (*renderer)->Render(path[i].camera_in_world, o.intrinsics, o.noise, i, threads);
    per_frame.push_back(Now() - t);
    rays += f.rays;
  }
  const double render_all = Now() - t_all;

  // One thread, for the per-core rate and the peer comparison.
  const int n1 = std::min<int>(peer_frames, static_cast<int>(path.size()));
  std::vector<double> one_thread, one_cpu;
  for (int i = 0; i < n1; ++i) {
    t = Now();
    const double c = ThreadCpu();
    (*renderer)->Render(path[i].camera_in_world, o.intrinsics, o.noise, i, 1);
    one_cpu.push_back(ThreadCpu() - c);
    one_thread.push_back(Now() - t);
  }
  const double pixels = static_cast<double>(o.intrinsics.width) * o.intrinsics.height;

  // The peer: CGAL AABB tree, first_intersection per pixel, one thread.
  const std::vector<Triangle> tris = Triangulate(kitchen->primitives);
  t = Now();
  Tree tree(tris.begin(), tris.end());
  tree.build();
  const double cgal_build = Now() - t;
  std::vector<double> cgal_frame, cgal_cpu;
  uint64_t agree = 0, both = 0;
  for (int i = 0; i < n1; ++i) {
    const Eigen::Isometry3d& cam = path[i].camera_in_world;
    RenderedFrame ours = (*renderer)->Render(cam, o.intrinsics, o.noise, i, threads);
    t = Now();
    const double c0 = ThreadCpu();
    const K::Point_3 eye(cam.translation().x(), cam.translation().y(), cam.translation().z());
    std::vector<double> depth(static_cast<size_t>(pixels), 0.0);
    for (int v = 0; v < o.intrinsics.height; ++v) {
      for (int u = 0; u < o.intrinsics.width; ++u) {
        const Eigen::Vector3d d =
            cam.rotation() * Eigen::Vector3d((u - o.intrinsics.cx) / o.intrinsics.fx,
                                             (v - o.intrinsics.cy) / o.intrinsics.fy, 1.0);
        const K::Ray_3 ray(eye, K::Vector_3(d.x(), d.y(), d.z()));
        const auto hit = tree.first_intersection(ray);
        if (!hit) continue;
        if (const K::Point_3* p = boost::get<K::Point_3>(&hit->first)) {
          const Eigen::Vector3d q(p->x(), p->y(), p->z());
          depth[static_cast<size_t>(v) * o.intrinsics.width + u] =
              (q - cam.translation()).dot(cam.rotation().col(2));
        }
      }
    }
    cgal_frame.push_back(Now() - t);
    cgal_cpu.push_back(ThreadCpu() - c0);
    for (size_t k = 0; k < depth.size(); ++k) {
      if (depth[k] <= 0 || ours.true_depth[k] <= 0) continue;
      ++both;
      agree += std::fabs(depth[k] - ours.true_depth[k]) < 0.005;
    }
  }

  // Whole capture as `somkb simulate` writes it (PNG encoding, episodes).
  t = Now();
  auto summary = SimulateCapture(o);
  const double capture_wall = Now() - t;
  if (!summary.ok()) {
    std::fprintf(stderr, "sim_render_bench: %s\n", summary.status().ToString().c_str());
    return 2;
  }
  std::error_code ec;
  fs::remove_all(out, ec);

  const double median = Median(per_frame), median1 = Median(one_thread), cgal = Median(cgal_frame);
  std::printf("render: median %.1f ms/frame, %d frames in %.2f s (%d threads), BVH build %.2f ms\n",
              1e3 * median, frames, render_all, threads, 1e3 * bvh_build);
  std::printf(
      "rays: %.2f Mrays/s with %d threads, %.2f Mrays/s on 1 thread (median frame %.1f ms)\n",
      rays / render_all / 1e6, threads, pixels / median1 / 1e6, 1e3 * median1);
  std::printf(
      "cpu (one thread, immune to machine load): BVH %.1f ms/frame = %.2f Mrays/s per core; CGAL "
      "%.1f ms/frame "
      "= %.2f Mrays/s; ratio %.1fx; 60 frames on 2 cores would take %.1f s\n",
      1e3 * Median(one_cpu), pixels / Median(one_cpu) / 1e6, 1e3 * Median(cgal_cpu),
      pixels / Median(cgal_cpu) / 1e6, Median(cgal_cpu) / Median(one_cpu),
      60 * Median(one_cpu) / 2);
  std::printf(
      "peer CGAL AABB_tree (%zu triangles, build %.1f ms): %.2f Mrays/s on 1 thread (median frame "
      "%.1f ms); "
      "BVH/CGAL speed ratio %.1fx; depths agree within 5 mm on %.1f%% of %llu common hits\n",
      tris.size(), 1e3 * cgal_build, pixels / cgal / 1e6, 1e3 * cgal, cgal / median1,
      both ? 100.0 * agree / both : 0.0, static_cast<unsigned long long>(both));
  std::printf(
      "capture: %d frames + %d episodes written in %.2f s wall (render %.2f s, encode+write %.2f "
      "s); "
      "%.0f kB per frame (rgb+depth PNG), %.1f MB in all\n",
      summary->frames, summary->interactions, capture_wall, summary->render_seconds,
      summary->write_seconds, summary->frame_bytes / 1e3 / std::max(1, summary->frames),
      summary->bytes / 1e6);
  return 0;
}
