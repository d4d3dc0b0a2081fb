// SPDX-License-Identifier: BSD-3-Clause
//
// Surface reconstruction of a merged oriented cloud: screened Poisson (PCL),
// then removal of the surface Poisson invents where there was no data (by
// sample density, and by the views' depth: a face that the views see through
// and none observes is free space), repair, and decimation to a target
// triangle count by quadric edge collapse (plane quadrics keep planes flat;
// trimmed borders collapse only along themselves): meshoptimizer's by
// default, CGAL's as the option it was. PCL, CGAL and meshoptimizer stay in
// the implementation. Note: the mapping module still links CGAL's
// GPL-3.0-or-later Surface_mesh_simplification package for that option (see
// LICENSE).
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "somkb/base/result.h"
#include "somkb/base/status.h"
#include "somkb/mapping/camera.h"
#include "somkb/mapping/capture.h"
#include "somkb/mapping/preprocess.h"

namespace somkb::mapping {

// An indexed triangle mesh in the world frame (metres). colors, when not
// empty, holds one RGB per vertex.
struct TriangleMesh {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<std::array<std::uint32_t, 3>> faces;
  std::vector<std::array<std::uint8_t, 3>> colors;
  double Area() const;
  // The axis-aligned bounds of the vertices a face uses (empty box when none).
  Eigen::AlignedBox3d Bounds() const;
};

// A registered depth image (and its colour) as the mesh stages use it.
struct PosedImage {
  CameraIntrinsics intrinsics;
  Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();
  std::vector<float> depth;                      // z in metres, row-major; 0 = no reading
  std::vector<std::array<std::uint8_t, 3>> rgb;  // row-major; empty when the view has no colour
};

// An organised view's depth and colour at a pose; InvalidArgument when the
// view is not organised or its size differs from the intrinsics'.
Result<PosedImage> MakePosedImage(const View& view,
                                  const CameraIntrinsics& intrinsics,
                                  const Eigen::Isometry3d& T_world_camera);

// How DecimateMesh collapses edges: meshoptimizer's quadric simplifier
// (MIT; vertices stay where Poisson put them) or CGAL's Garland-Heckbert
// edge collapse (GPL-3.0-or-later; optimal placement, several times slower).
enum class Decimator { kMeshoptimizer, kCgal };

// Options of ReconstructSurface. Validate() names the first bad field.
struct SurfaceOptions {
  int poisson_depth = 9;         // octree depth (cell = scene extent / 2^depth)
  float samples_per_node = 1.5;  // PCL Poisson: more = smoother, fewer small features
  // Depths at which PCL's solver and iso-surface extraction split the octree
  // into blocks (less memory, more time); 0 = PoissonSurface's choice.
  int poisson_solver_divide = 0;
  int poisson_iso_divide = 0;
  // Faces with a vertex farther than this from every input point are removed
  // (what the issue counts as invented is 2 cm).
  double trim_distance = 0.015;
  // A vertex is seen through by a view when it lies this far in front of the
  // depth the view observed there, and observed when within it.
  double carve_margin = 0.03;
  // Connected pieces smaller than this after trimming are dropped (Poisson's bubbles).
  std::size_t min_component_faces = 50;
  std::size_t target_triangles = 60000;  // 0 = no decimation
  Decimator decimator = Decimator::kMeshoptimizer;
  int threads = 2;
  Status Validate() const;
};

// What ReconstructSurface did, step by step.
struct SurfaceReport {
  std::size_t input_points = 0;
  std::size_t poisson_triangles = 0;
  std::size_t density_trimmed = 0;    // faces removed far from every point
  std::size_t carved = 0;             // faces removed as seen through
  std::size_t small_components = 0;   // faces removed in small pieces
  std::size_t repaired = 0;           // degenerate or duplicate faces dropped
  std::size_t before_decimation = 0;  // triangles
  std::size_t triangles = 0;          // final
  double poisson_seconds = 0, trim_seconds = 0, decimate_seconds = 0;
};

// The whole surface stage. The cloud needs normals (InvalidArgument telling
// how to get them otherwise); views may be empty (no carving then).
Result<TriangleMesh> ReconstructSurface(const PointSet& cloud,
                                        const std::vector<PosedImage>& views,
                                        const SurfaceOptions& options,
                                        SurfaceReport* report = nullptr);

// The steps, for tests and figure drivers.

// Untrimmed screened Poisson (PCL) of an oriented cloud at this depth
// (solver_divide, iso_divide as in SurfaceOptions).
Result<TriangleMesh> PoissonSurface(const PointSet& cloud,
                                    int depth,
                                    float samples_per_node = 1.5f,
                                    int threads = 2,
                                    int solver_divide = 0,
                                    int iso_divide = 0);
// Removes faces with a vertex farther than max_distance from every point;
// returns how many.
std::size_t TrimByDensity(TriangleMesh& mesh, const PointSet& cloud, double max_distance);
// Removes faces whose three vertices are seen through by a view and observed
// by none; returns how many.
std::size_t TrimSeenThrough(TriangleMesh& mesh,
                            const std::vector<PosedImage>& views,
                            double margin,
                            int threads = 2);
// Removes edge-connected pieces with fewer faces than min_faces; returns how many faces.
std::size_t RemoveSmallComponents(TriangleMesh& mesh, std::size_t min_faces);
// Drops faces with an out-of-range index, a repeated vertex, a non-finite
// vertex or no area, and duplicate faces; compacts the vertices. Returns how
// many faces were dropped.
std::size_t RepairMesh(TriangleMesh& mesh);
// Quadric edge collapse to at most target_triangles; the mesh must be
// repaired. CGAL's splits non-manifold vertices first; meshoptimizer's leaves
// them (and the topology) as they are, so it may stop short of the target.
Status DecimateMesh(TriangleMesh& mesh,
                    std::size_t target_triangles,
                    Decimator how = Decimator::kMeshoptimizer);

// Distances from points to their nearest neighbour in a point set, through a
// hash grid of cell `cell`; points with none within `cell` get +infinity.
std::vector<float> NearestDistances(const std::vector<Eigen::Vector3f>& queries,
                                    const std::vector<Eigen::Vector3f>& points,
                                    double cell);

}  // namespace somkb::mapping
