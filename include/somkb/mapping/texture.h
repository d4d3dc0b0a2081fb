// SPDX-License-Identifier: BSD-3-Clause
//
// Texturing of a reconstructed mesh from the registered colour views: charts,
// an atlas, per-face view selection, exposure levelling and a bake.
//
// Charts: faces grow from the largest remaining face while their normal stays
// within max_chart_angle_deg of the seed's, so a planar region (a front, the
// counter top, a wall) is one chart, and every chart is projected
// orthographically along its seed normal. That projection is exact for planes
// (most of a kitchen) and, with every normal within the cone, never flips a
// triangle, with a stretch of at most 1/cos(cone) elsewhere: the simpler
// choice instead of LSCM (which needs CGAL's GPL parameterisation package and
// disc-like cuts), justified by the flips/overlap/fill figures of the driver.
// Charts, each turned to its smallest bounding rectangle (OpenCV's
// minAreaRect), are packed by a skyline of their outlines in any of four
// quarter turns (faces that would overlap in a chart's map are grown into
// charts of their own first) into one atlas at a texel size from the views
// (their median pixel footprint on the faces they texture).
//
// Views: a face takes the view that sees it best (z-buffer of the mesh in
// each view, agreement with the view's depth, view angle and distance),
// biased toward its chart's most used view so charts rarely switch views.
// Exposure: one gain per view by a global least-squares levelling of the
// log-intensities of faces seen by several views (as Waechter et al. 2014).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

#include "somkb/base/result.h"
#include "somkb/mapping/surface.h"

namespace somkb::mapping {

// A mesh with one UV per vertex (vertices are split where charts meet) and
// its atlas image. uv (0,0) is the atlas's top-left corner, v grows downward
// (glTF's convention).
struct TexturedMesh {
  TriangleMesh mesh;
  std::vector<Eigen::Vector2f> uvs;  // one per mesh vertex, in [0, 1]
  std::vector<std::uint32_t> face_chart;
  int atlas_width = 0;
  int atlas_height = 0;
  std::vector<std::uint8_t> atlas;  // RGB, row-major, top row first
};

// Options of TextureMesh. Validate() names the first bad field.
struct TextureOptions {
  double texel_size = 0.0;        // m per texel; 0 = the views' median footprint
  double min_texel_size = 0.002;  // never finer than this (m)
  int max_atlas_size = 4096;      // texels per side; the texel grows to fit
  double max_chart_angle_deg = 35.0;
  int padding = 2;  // texels around each chart
  // Pack charts by their outlines (a chart sinks into the skyline as far as
  // its own lower outline allows) rather than by their rectangles. Off by
  // default: on the 60-view kitchen it gained no fill (56.6% against 56.9%)
  // and cost 2-3 s of the texture stage; it pays for interlocking shapes.
  bool pack_by_outline = false;
  double max_view_angle_deg = 75.0;
  double depth_tolerance = 0.03;  // m: a face is visible where the view's depth agrees
  bool level_exposure = true;
  int zbuffer_downsample = 2;  // the visibility z-buffer is this many times coarser
  int threads = 2;
  Status Validate() const;
};

// What TextureMesh did.
struct TextureReport {
  std::size_t charts = 0;
  std::size_t faces_without_view = 0;  // got the chart's mean colour
  double texel_size = 0;
  double fill = 0;     // fraction of the atlas covered by triangles
  double packing = 0;  // the charts' rectangles over the atlas (above 1 when outlines interlock)
  std::vector<double> gains;  // per view
  double seconds = 0;
};

// Textures `mesh` from `views` (which need colour). InvalidArgument when no
// view has colour or the mesh is empty.
Result<TexturedMesh> TextureMesh(const TriangleMesh& mesh,
                                 const std::vector<PosedImage>& views,
                                 const TextureOptions& options,
                                 TextureReport* report = nullptr);

// UV quality: triangles with non-positive UV area, triangles whose interior
// shares an atlas texel centre with another triangle's, and the atlas fill.
struct UvCheck {
  std::size_t flipped = 0;
  std::size_t overlapping = 0;
  double fill = 0;
};
UvCheck CheckUvs(const TexturedMesh& textured);

// Per-view gains that level the views' exposure (geometric mean 1), from
// the faces' mean log-intensity in each view that sees them: samples[f] lists
// (view, intensity > 0) pairs. Exposed for tests.
std::vector<double> LevelExposure(
    std::size_t views, const std::vector<std::vector<std::pair<std::uint32_t, float>>>& samples);

}  // namespace somkb::mapping
