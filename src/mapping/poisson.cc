// SPDX-License-Identifier: BSD-3-Clause
//
// Screened Poisson reconstruction through PCL (its port of Kazhdan's code,
// BSD): in a file of its own because PCL's surface headers are slow.
//
// Why PCL's and not CGAL's: CGAL's Poisson took 181 s and 3.1 GB on a kitchen
// and aborted on 2 of 5 inputs (issue 18); PCL's is ~10x faster at depth 9
// and its invented surface is trimmed afterwards anyway (surface.cc).
#include <fcntl.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/surface/poisson.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <mutex>

#include "somkb/mapping/surface.h"

namespace somkb::mapping {
namespace {

// PCL's marching cubes reports with printf on stdout ("Vertex pair not in
// list 2 [8] (105 117 75)") each coarse leaf (depth 8 beside depth-9 nodes)
// whose iso-edges it could not pair up: at most a missing triangle or a
// small hole there, which the repair and the trimming after it tolerate. A
// user of `somkb import` cannot act on them, so stdout is sent to /dev/null
// for the reconstruction (60-frame kitchen: 2-3 such lines at depth 9, none
// at depth 8). One reconstruction at a time holds the redirection.
class QuietStdout {
 public:
  QuietStdout() : lock_(Mutex()) {
    std::fflush(stdout);
    saved_ = dup(STDOUT_FILENO);
    const int null = open("/dev/null", O_WRONLY | O_CLOEXEC);
    if (saved_ >= 0 && null >= 0) dup2(null, STDOUT_FILENO);
    if (null >= 0) close(null);
  }
  ~QuietStdout() {
    std::fflush(stdout);
    if (saved_ >= 0) {
      dup2(saved_, STDOUT_FILENO);
      close(saved_);
    }
  }
  QuietStdout(const QuietStdout&) = delete;
  QuietStdout& operator=(const QuietStdout&) = delete;

 private:
  static std::mutex& Mutex() {
    static std::mutex m;
    return m;
  }
  std::lock_guard<std::mutex> lock_;
  int saved_ = -1;
};

}  // namespace

Result<TriangleMesh> PoissonSurface(const PointSet& cloud,
                                    int depth,
                                    float samples_per_node,
                                    int threads,
                                    int solver_divide,
                                    int iso_divide) {
  if (!cloud.has_normals())
    return InvalidArgumentError(
        "mesh: the cloud has no normals; Poisson needs an oriented cloud (use the cloud.ply "
        "that `somkb import` writes, or estimate normals oriented toward the sensor first)");
  if (cloud.normals.size() != cloud.points.size())
    return InvalidArgumentError("mesh: the cloud has " + std::to_string(cloud.points.size()) +
                                " points but " + std::to_string(cloud.normals.size()) + " normals");
  pcl::PointCloud<pcl::PointNormal>::Ptr in(new pcl::PointCloud<pcl::PointNormal>);
  in->reserve(cloud.size());
  std::size_t bad = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3f& p = cloud.points[i];
    const Eigen::Vector3f& n = cloud.normals[i];
    const float len = n.norm();
    // A zero or non-finite normal would put a NaN into the solver's samples.
    if (!p.allFinite() || !n.allFinite() || !(len > 1e-6f)) {
      ++bad;
      continue;
    }
    pcl::PointNormal q;
    q.getVector3fMap() = p;
    q.getNormalVector3fMap() = n / len;
    q.curvature = 0;
    in->push_back(q);
  }
  if (in->size() < 100)
    return InvalidArgumentError("mesh: only " + std::to_string(in->size()) + " of " +
                                std::to_string(cloud.size()) +
                                " points have a finite position and normal (" +
                                std::to_string(bad) + " bad); Poisson needs at least 100");
  pcl::search::KdTree<pcl::PointNormal>::Ptr tree(new pcl::search::KdTree<pcl::PointNormal>);
  tree->setInputCloud(in);
  pcl::Poisson<pcl::PointNormal> poisson;
  poisson.setDepth(depth);
  poisson.setSamplesPerNode(samples_per_node);
  poisson.setThreads(threads);
  poisson.setManifold(true);
  // One block (divide = depth) unless told otherwise: PCL's default of 8
  // solves a depth-9 octree in overlapping blocks, which on the 60-frame
  // kitchen (545,877 points) took 40.7 s CPU and 429 MB against 33.6 s and
  // 801 MB in one block (same load, same run; depth 8 took 12.3 s, 261 MB).
  poisson.setSolverDivide(solver_divide > 0 ? solver_divide : depth);
  poisson.setIsoDivide(iso_divide > 0 ? iso_divide : depth);
  poisson.setInputCloud(in);
  poisson.setSearchMethod(tree);
  pcl::PointCloud<pcl::PointNormal> points;
  std::vector<pcl::Vertices> polygons;
  {
    QuietStdout quiet;
    poisson.reconstruct(points, polygons);
  }
  TriangleMesh mesh;
  mesh.vertices.reserve(points.size());
  for (const auto& p : points) mesh.vertices.push_back(p.getVector3fMap());
  mesh.faces.reserve(polygons.size());
  for (const auto& poly : polygons) {
    // Manifold output is triangles; fan anything larger.
    for (std::size_t k = 1; k + 1 < poly.vertices.size(); ++k)
      mesh.faces.push_back({static_cast<std::uint32_t>(poly.vertices[0]),
                            static_cast<std::uint32_t>(poly.vertices[k]),
                            static_cast<std::uint32_t>(poly.vertices[k + 1])});
  }
  if (mesh.faces.empty())
    return FailedPreconditionError("mesh: Poisson produced no surface from " +
                                   std::to_string(in->size()) +
                                   " points; are they spread over more than a few cells?");
  return mesh;
}

}  // namespace somkb::mapping
