// SPDX-License-Identifier: BSD-3-Clause
//
// Texturing of a reconstructed box scene: UVs without flips or overlaps,
// a filled atlas whose colours are the views', and exposure levelling.
#include "somkb/mapping/texture.h"

#include <gtest/gtest.h>

#include <cmath>

#include "mesh_test_util.h"

namespace somkb::mapping {
namespace {

using test_support::Box;
using test_support::RenderScene;

struct Textured {
  std::vector<sim::Primitive> boxes;
  test_support::RenderedScene scene;
  TriangleMesh mesh;
};

const Textured& Fixture() {
  static const Textured* t = [] {
    auto* x = new Textured;
    x->boxes = {Box({0, 0, -0.05}, {2.0, 2.0, 0.1}, {0.3, 0.5, 0.8}),
                Box({0, 0.9, 0.6}, {2.0, 0.1, 1.2}, {0.9, 0.8, 0.3}),
                Box({0.0, 0.45, 0.3}, {0.5, 0.5, 0.6}, {0.8, 0.2, 0.2})};
    std::vector<Eigen::Vector3d> eyes;
    for (int i = 0; i < 4; ++i) eyes.emplace_back(-0.6 + 0.4 * i, -0.9, 1.3);
    x->scene = RenderScene(x->boxes, eyes, {0, 0.5, 0.4});
    SurfaceOptions o;
    o.poisson_depth = 8;
    o.target_triangles = 3000;
    auto m = ReconstructSurface(x->scene.cloud, x->scene.views, o);
    if (m.ok()) x->mesh = std::move(*m);
    return x;
  }();
  return *t;
}

TEST(TextureTest, UvsHaveNoFlipsNorOverlapsAndTheAtlasIsFilled) {
  const Textured& f = Fixture();
  ASSERT_FALSE(f.mesh.faces.empty());
  TextureOptions o;
  o.texel_size = 0.005;
  TextureReport rep;
  auto t = TextureMesh(f.mesh, f.scene.views, o, &rep);
  ASSERT_TRUE(t.ok()) << t.status().message();
  EXPECT_EQ(t->mesh.faces.size(), f.mesh.faces.size());
  ASSERT_EQ(t->uvs.size(), t->mesh.vertices.size());
  for (const auto& uv : t->uvs) {
    EXPECT_GE(uv.x(), 0.0f);
    EXPECT_LE(uv.x(), 1.0f);
    EXPECT_GE(uv.y(), 0.0f);
    EXPECT_LE(uv.y(), 1.0f);
  }
  const UvCheck check = CheckUvs(*t);
  EXPECT_EQ(check.flipped, 0u);
  EXPECT_EQ(check.overlapping, 0u);
  // Charts turned to their smallest rectangles and packed by a skyline.
  EXPECT_GT(check.fill, 0.6) << "atlas fill";
  EXPECT_NEAR(check.fill, rep.fill, 0.05);
  // Planar regions are single charts: far fewer charts than faces.
  EXPECT_LT(rep.charts * 5, f.mesh.faces.size());
  // Four 160x120 views: faces seen only beyond 75 degrees (box sides,
  // Poisson's rounded edges) get their chart's mean colour; about 10% here.
  EXPECT_LT(rep.faces_without_view * 7, f.mesh.faces.size());
  // The floor (blue) is textured blue: sample the vertex colours of floor vertices.
  double blue = 0, red = 0;
  int n = 0;
  for (std::size_t v = 0; v < t->mesh.vertices.size(); ++v) {
    const auto& p = t->mesh.vertices[v];
    if (std::abs(p.z()) < 0.01f && p.y() < 0.0f && p.y() > -0.6f) {
      blue += t->mesh.colors[v][2];
      red += t->mesh.colors[v][0];
      ++n;
    }
  }
  ASSERT_GT(n, 10);
  EXPECT_GT(blue / n, red / n + 30) << "floor colour is not the floor's";
}

// Eight flat L-shaped pieces seen from above: each is a chart of its own
// (they share no edge), 51% of its rectangle, 36% of it with the 2-texel
// border (11.4 mm texels: 22 x 22 texels and 26 x 26 padded). Packed by their
// outlines the Ls interlock, so the atlas fill passes what any packing of
// their rectangles could reach.
TEST(TextureTest, LShapedChartsInterlockInTheAtlas) {
  TriangleMesh m;
  const float cell = 0.025f;
  for (int piece = 0; piece < 8; ++piece) {
    const float ox = -0.7f + 0.36f * static_cast<float>(piece % 4);
    const float oy = -0.35f + 0.36f * static_cast<float>(piece / 4);
    const auto base = static_cast<std::uint32_t>(m.vertices.size());
    for (int y = 0; y <= 10; ++y)
      for (int x = 0; x <= 10; ++x) m.vertices.push_back({ox + x * cell, oy + y * cell, 0.0f});
    auto id = [&](int x, int y) { return base + static_cast<std::uint32_t>(y * 11 + x); };
    for (int y = 0; y < 10; ++y)
      for (int x = 0; x < 10; ++x) {
        if (x >= 3 && y >= 3) continue;  // the notch
        m.faces.push_back({id(x, y), id(x + 1, y), id(x + 1, y + 1)});
        m.faces.push_back({id(x, y), id(x + 1, y + 1), id(x, y + 1)});
      }
  }
  // One camera 1.5 m above, looking down; its depth is the plane's.
  PosedImage view;
  view.intrinsics.width = 160;
  view.intrinsics.height = 120;
  view.intrinsics.fx = view.intrinsics.fy = 131.25;
  view.intrinsics.cx = 79.5;
  view.intrinsics.cy = 59.5;
  Eigen::Matrix3d r;
  r.col(0) = Eigen::Vector3d::UnitX();
  r.col(1) = -Eigen::Vector3d::UnitY();
  r.col(2) = -Eigen::Vector3d::UnitZ();
  view.T_world_camera.linear() = r;
  view.T_world_camera.translation() = Eigen::Vector3d(0, 0, 1.5);
  view.depth.assign(160 * 120, 1.5f);
  view.rgb.resize(160 * 120);
  for (std::size_t i = 0; i < view.rgb.size(); ++i)
    view.rgb[i] = {static_cast<std::uint8_t>(100 + i % 50), 140, 160};
  TextureReport rep;
  TextureOptions opt;
  opt.pack_by_outline = true;
  auto t = TextureMesh(m, {view}, opt, &rep);
  ASSERT_TRUE(t.ok()) << t.status().message();
  EXPECT_EQ(rep.charts, 8u);
  EXPECT_EQ(rep.faces_without_view, 0u);
  const UvCheck check = CheckUvs(*t);
  EXPECT_EQ(check.flipped, 0u);
  EXPECT_EQ(check.overlapping, 0u);
  EXPECT_GT(check.fill, 0.37) << "atlas " << t->atlas_width << "x" << t->atlas_height;
}

TEST(TextureTest, ExposureLevellingRecoversGainsBetweenViews) {
  // Three views of 50 faces; view 1 is 20% brighter, view 2 20% darker.
  std::vector<std::vector<std::pair<std::uint32_t, float>>> samples;
  for (int f = 0; f < 50; ++f) {
    const float radiance = 40.0f + 3.0f * f;
    samples.push_back({{0, radiance}, {1, radiance * 1.2f}, {2, radiance * 0.8f}});
  }
  const auto g = LevelExposure(3, samples);
  ASSERT_EQ(g.size(), 3u);
  EXPECT_NEAR(g[1] / g[0], 1 / 1.2, 0.01);
  EXPECT_NEAR(g[2] / g[0], 1 / 0.8, 0.01);
  EXPECT_NEAR(g[0] * g[1] * g[2], 1.0, 0.01);
}

TEST(TextureTest, ViewsWithoutColourAreAClearError) {
  const Textured& f = Fixture();
  ASSERT_FALSE(f.mesh.faces.empty());
  auto views = f.scene.views;
  for (auto& v : views) v.rgb.clear();
  auto t = TextureMesh(f.mesh, views, {});
  ASSERT_FALSE(t.ok());
  EXPECT_NE(t.status().message().find("no view has colour"), std::string::npos);
  EXPECT_FALSE(TextureMesh(TriangleMesh{}, f.scene.views, {}).ok());
}

}  // namespace
}  // namespace somkb::mapping
