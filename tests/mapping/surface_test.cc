// SPDX-License-Identifier: BSD-3-Clause
//
// The surface stage on rendered box scenes with exact truth: accuracy of the
// trimmed, decimated mesh; trimming of what Poisson invents; bad input.
#include "somkb/mapping/surface.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "mesh_test_util.h"

namespace somkb::mapping {
namespace {

using test_support::Box;
using test_support::DistanceToBoxes;
using test_support::RenderScene;
using test_support::SampleSurface;

// A floor, a back wall and a cabinet-sized box, seen from five eyes in front.
struct BoxScene {
  std::vector<sim::Primitive> boxes;
  test_support::RenderedScene rendered;
};

const BoxScene& Scene() {
  static const BoxScene* scene = [] {
    auto* s = new BoxScene;
    s->boxes = {Box({0, 0, -0.05}, {2.4, 2.4, 0.1}, {0.6, 0.6, 0.6}),
                Box({0, 1.0, 0.6}, {2.4, 0.1, 1.2}, {0.8, 0.7, 0.6}),
                Box({0.1, 0.55, 0.35}, {0.6, 0.6, 0.7}, {0.7, 0.3, 0.2})};
    std::vector<Eigen::Vector3d> eyes;
    for (int i = 0; i < 5; ++i) eyes.emplace_back(-0.8 + 0.4 * i, -0.9, 1.3);
    s->rendered = RenderScene(s->boxes, eyes, {0.0, 0.6, 0.4});
    return s;
  }();
  return *scene;
}

TEST(SurfaceTest, BoxSceneIsWithinToleranceOfTruth) {
  const BoxScene& s = Scene();
  SurfaceOptions o;
  o.poisson_depth = 8;
  o.target_triangles = 4000;
  SurfaceReport rep;
  auto mesh = ReconstructSurface(s.rendered.cloud, s.rendered.views, o, &rep);
  ASSERT_TRUE(mesh.ok()) << mesh.status().message();
  EXPECT_LE(mesh->faces.size(), 4000u);
  EXPECT_GT(rep.poisson_triangles, rep.before_decimation);
  std::vector<double> d;
  for (const auto& p : SampleSurface(*mesh, 0.01)) d.push_back(DistanceToBoxes(s.boxes, p));
  ASSERT_GT(d.size(), 1000u);
  std::sort(d.begin(), d.end());
  double mean = 0;
  for (double x : d) mean += x;
  mean /= static_cast<double>(d.size());
  const double p95 = d[d.size() * 95 / 100];
  EXPECT_LT(mean, 0.006) << "mean distance to the truth " << mean;
  EXPECT_LT(p95, 0.02) << "95th percentile " << p95;
  // Coverage: the truth points the views saw (the cloud) lie near the mesh.
  std::vector<Eigen::Vector3f> dense;
  for (const auto& p : SampleSurface(*mesh, 0.004)) dense.push_back(p.cast<float>());
  const auto near = NearestDistances(s.rendered.cloud.points, dense, 0.02);
  std::size_t covered = 0;
  for (float x : near) covered += x < 0.02f;
  EXPECT_GT(static_cast<double>(covered) / near.size(), 0.95);
}

TEST(SurfaceTest, TrimmingRemovesTheSurfaceBehindAWallNoViewSaw) {
  // A free-standing wall on a floor that ends at it; Poisson closes the
  // volume, inventing the wall's back and the space behind it.
  // A 40 cm thick wall (front at y = 0.5) taller than the eyes: its top and
  // back are never seen.
  const std::vector<sim::Primitive> boxes = {
      Box({0, -0.5, -0.05}, {2.0, 2.0, 0.1}, {0.6, 0.6, 0.6}),
      Box({0, 0.7, 0.6}, {2.0, 0.4, 1.2}, {0.8, 0.7, 0.6})};
  std::vector<Eigen::Vector3d> eyes;
  for (int i = 0; i < 4; ++i) eyes.emplace_back(-0.6 + 0.4 * i, -1.2, 1.0);
  const auto scene = RenderScene(boxes, eyes, {0, 0.4, 0.4});
  auto behind = [](const TriangleMesh& m) {
    double a = 0;
    for (const auto& f : m.faces) {
      const Eigen::Vector3f c = (m.vertices[f[0]] + m.vertices[f[1]] + m.vertices[f[2]]) / 3;
      if (c.y() > 0.6f) {
        a +=
            0.5 *
            (m.vertices[f[1]] - m.vertices[f[0]]).cross(m.vertices[f[2]] - m.vertices[f[0]]).norm();
      }
    }
    return a;
  };
  auto raw = PoissonSurface(scene.cloud, 8);
  ASSERT_TRUE(raw.ok()) << raw.status().message();
  EXPECT_GT(behind(*raw), 0.2) << "untrimmed Poisson should close the wall's back";
  SurfaceOptions o;
  o.poisson_depth = 8;
  o.target_triangles = 0;
  auto trimmed = ReconstructSurface(scene.cloud, scene.views, o);
  ASSERT_TRUE(trimmed.ok()) << trimmed.status().message();
  EXPECT_LT(behind(*trimmed), 0.01) << "surface left behind the wall (m^2)";
  // What was seen stays: the wall's front (2 m x 1.2 m) and the floor.
  EXPECT_GT(trimmed->Area(), 2.0);
}

TEST(SurfaceTest, SeenThroughFacesAreCarvedObservedAndOccludedOnesKept) {
  // One camera at the origin looking down +z at a depth of 2 m everywhere.
  PosedImage img;
  img.intrinsics.width = 64;
  img.intrinsics.height = 48;
  img.intrinsics.fx = img.intrinsics.fy = 50;
  img.intrinsics.cx = 31.5;
  img.intrinsics.cy = 23.5;
  img.depth.assign(64 * 48, 2.0f);
  TriangleMesh m;
  for (float z : {1.0f, 2.0f, 3.0f}) {
    const auto b = static_cast<std::uint32_t>(m.vertices.size());
    m.vertices.push_back({-0.1f * z, -0.1f * z, z});
    m.vertices.push_back({0.1f * z, -0.1f * z, z});
    m.vertices.push_back({0.0f, 0.1f * z, z});
    m.faces.push_back({b, b + 1, b + 2});
  }
  EXPECT_EQ(TrimSeenThrough(m, {img}, 0.03), 1u);
  ASSERT_EQ(m.faces.size(), 2u);
  for (const auto& f : m.faces) EXPECT_GT(m.vertices[f[0]].z(), 1.5f);
}

TEST(SurfaceTest, CloudWithoutNormalsIsAClearError) {
  PointSet cloud = Scene().rendered.cloud;
  cloud.normals.clear();
  auto mesh = ReconstructSurface(cloud, {}, SurfaceOptions{});
  ASSERT_FALSE(mesh.ok());
  EXPECT_EQ(mesh.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(mesh.status().message().find("no normals"), std::string::npos)
      << mesh.status().message();
}

TEST(SurfaceTest, BadNormalsAreDroppedAndTooFewPointsAreAnError) {
  PointSet cloud = Scene().rendered.cloud;
  for (std::size_t i = 0; i < cloud.size(); i += 3) cloud.normals[i] = Eigen::Vector3f::Zero();
  for (std::size_t i = 1; i < cloud.size(); i += 7)
    cloud.normals[i] = Eigen::Vector3f::Constant(std::nanf(""));
  auto mesh = PoissonSurface(cloud, 7);
  ASSERT_TRUE(mesh.ok()) << mesh.status().message();
  EXPECT_GT(mesh->faces.size(), 100u);
  PointSet tiny;
  tiny.points.assign(10, Eigen::Vector3f::Zero());
  tiny.normals.assign(10, Eigen::Vector3f::UnitZ());
  auto none = PoissonSurface(tiny, 7);
  ASSERT_FALSE(none.ok());
  EXPECT_NE(none.status().message().find("at least 100"), std::string::npos);
}

TEST(SurfaceTest, DegenerateFacesAreRepairedAndDecimationSurvivesThem) {
  // A 40x40 grid plane with degenerate, duplicate, out-of-range and NaN faces mixed in.
  TriangleMesh m;
  const int n = 40;
  for (int y = 0; y <= n; ++y)
    for (int x = 0; x <= n; ++x) m.vertices.push_back({x * 0.02f, y * 0.02f, 0.0f});
  auto id = [&](int x, int y) { return static_cast<std::uint32_t>(y * (n + 1) + x); };
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      m.faces.push_back({id(x, y), id(x + 1, y), id(x + 1, y + 1)});
      m.faces.push_back({id(x, y), id(x + 1, y + 1), id(x, y + 1)});
    }
  const std::size_t good = m.faces.size();
  m.faces.push_back({0, 0, 1});                       // repeated vertex
  m.faces.push_back({id(0, 0), id(1, 0), id(2, 0)});  // collinear: no area
  m.faces.push_back({id(0, 0), id(1, 0), id(1, 1)});  // duplicate
  m.faces.push_back({0, 1, 999999});                  // out of range
  m.vertices.push_back(Eigen::Vector3f::Constant(std::nanf("")));
  m.faces.push_back({0, 1, static_cast<std::uint32_t>(m.vertices.size() - 1)});  // NaN vertex
  EXPECT_EQ(RepairMesh(m), 5u);
  EXPECT_EQ(m.faces.size(), good);
  for (Decimator how : {Decimator::kMeshoptimizer, Decimator::kCgal}) {
    TriangleMesh d = m;
    ASSERT_TRUE(DecimateMesh(d, 200, how).ok());
    EXPECT_LE(d.faces.size(), 220u);
    EXPECT_GT(d.faces.size(), 10u);
    // A plane stays a plane, and its border stays where it was.
    Eigen::AlignedBox3d box = d.Bounds();
    EXPECT_NEAR(box.min().z(), 0.0, 1e-6);
    EXPECT_NEAR(box.max().z(), 0.0, 1e-6);
    EXPECT_NEAR(box.max().x(), 0.8, 1e-3);
    EXPECT_NEAR(d.Area(), 0.64, 1e-3);
  }
}

TEST(SurfaceTest, OptionsAreValidated) {
  SurfaceOptions o;
  o.poisson_depth = 3;
  EXPECT_NE(o.Validate().message().find("poisson_depth"), std::string::npos);
  o = {};
  o.target_triangles = 5;
  EXPECT_NE(o.Validate().message().find("target_triangles"), std::string::npos);
}

}  // namespace
}  // namespace somkb::mapping
