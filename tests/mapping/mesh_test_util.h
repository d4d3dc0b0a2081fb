// SPDX-License-Identifier: BSD-3-Clause
//
// Scenes of boxes rendered by the simulator for the mesh stage's tests: the
// views as PosedImages, their merged oriented cloud, and the exact distance
// of a point to the primitives (the truth surface).
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include "somkb/mapping/preprocess.h"
#include "somkb/mapping/surface.h"
#include "somkb/sim/renderer.h"

namespace somkb::mapping::test_support {

inline sim::Primitive Box(const Eigen::Vector3d& centre,
                          const Eigen::Vector3d& size,
                          const Eigen::Vector3f& albedo,
                          sim::SurfacePattern pattern = sim::SurfacePattern::kPlain) {
  sim::Primitive p;
  p.shape = sim::PrimitiveShape::kBox;
  p.pose = Eigen::Isometry3d(Eigen::Translation3d(centre));
  p.half_extents = size / 2;
  p.material.albedo = albedo;
  p.material.pattern = pattern;
  return p;
}

// Unsigned distance from p to the surface of the nearest box.
inline double DistanceToBoxes(const std::vector<sim::Primitive>& boxes, const Eigen::Vector3d& p) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& b : boxes) {
    const Eigen::Vector3d q = (b.pose.inverse() * p).cwiseAbs();
    const Eigen::Vector3d out = (q - b.half_extents).cwiseMax(0.0);
    const double d = out.squaredNorm() > 0 ? out.norm() : (b.half_extents - q).minCoeff();
    best = std::min(best, d);
  }
  return best;
}

struct RenderedScene {
  std::vector<PosedImage> views;
  PointSet cloud;  // merged, 1 cm voxels, normals toward the cameras
};

// Renders the boxes from eyes looking at target, 160x120 Kinect-like frames.
inline RenderedScene RenderScene(const std::vector<sim::Primitive>& boxes,
                                 const std::vector<Eigen::Vector3d>& eyes,
                                 const Eigen::Vector3d& target,
                                 bool noise = true) {
  RenderedScene scene;
  auto renderer = sim::SceneRenderer::Create(boxes, Eigen::Vector3d(0, -1, 2.5));
  CameraIntrinsics k;
  k.width = 160;
  k.height = 120;
  k.fx = k.fy = 525.0 / 4;
  k.cx = 79.5;
  k.cy = 59.5;
  sim::DepthNoiseModel model;
  model.enabled = noise;
  PointSet all;
  std::uint64_t seed = 1;
  for (const Eigen::Vector3d& eye : eyes) {
    const Eigen::Isometry3d pose = sim::LookAt(eye, target);
    const sim::RenderedFrame f = (*renderer)->Render(pose, k, model, seed++, 1);
    PosedImage img;
    img.intrinsics = k;
    img.T_world_camera = pose;
    img.depth = f.depth;
    img.rgb.resize(f.depth.size());
    PointSet view;
    for (int r = 0; r < k.height; ++r)
      for (int u = 0; u < k.width; ++u) {
        const std::size_t i = static_cast<std::size_t>(r) * k.width + u;
        img.rgb[i] = {f.rgb[i * 3], f.rgb[i * 3 + 1], f.rgb[i * 3 + 2]};
        const float z = f.depth[i];
        if (z <= 0) continue;
        const Eigen::Vector3d pc((u - k.cx) * z / k.fx, (r - k.cy) * z / k.fy, z);
        view.points.push_back((pose * pc).cast<float>());
        view.colors.push_back(img.rgb[i]);
      }
    view = VoxelDownsample(view, 0.01);
    EstimateNormals(view, 16, pose.translation().cast<float>(), 1);
    for (std::size_t i = 0; i < view.size(); ++i) {
      all.points.push_back(view.points[i]);
      all.normals.push_back(view.normals[i]);
      all.colors.push_back(view.colors[i]);
    }
    scene.views.push_back(std::move(img));
  }
  scene.cloud = VoxelDownsample(all, 0.01);
  return scene;
}

// Points spread over the mesh's faces (about one per `spacing` squared).
inline std::vector<Eigen::Vector3d> SampleSurface(const TriangleMesh& m, double spacing) {
  std::vector<Eigen::Vector3d> out;
  for (const auto& f : m.faces) {
    const Eigen::Vector3d a = m.vertices[f[0]].cast<double>();
    const Eigen::Vector3d b = m.vertices[f[1]].cast<double>();
    const Eigen::Vector3d c = m.vertices[f[2]].cast<double>();
    const double area = 0.5 * (b - a).cross(c - a).norm();
    const int n = std::max(1, static_cast<int>(std::ceil(std::sqrt(area) / spacing)));
    for (int i = 0; i < n; ++i)
      for (int j = 0; i + j < n; ++j) {
        const double u = (i + 1.0 / 3) / n, v = (j + 1.0 / 3) / n;
        out.push_back(a + u * (b - a) + v * (c - a));
      }
  }
  return out;
}

}  // namespace somkb::mapping::test_support
