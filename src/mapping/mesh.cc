// SPDX-License-Identifier: BSD-3-Clause
//
// The mesh stage: surface, then texture (or vertex colours from the cloud).
#include "somkb/mapping/mesh.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <unordered_map>

namespace somkb::mapping {
namespace {

// Vertex colours from the nearest cloud point (grey where none is near).
void ColourFromCloud(TriangleMesh& mesh, const PointSet& cloud) {
  mesh.colors.assign(mesh.vertices.size(), {160, 160, 160});
  if (!cloud.has_colors()) return;
  // The cloud's nearest point, found as the nearest of a 3 cm grid.
  std::vector<std::uint32_t> nearest(mesh.vertices.size(), UINT32_MAX);
  const double cell = 0.03;
  const std::vector<float> d = NearestDistances(mesh.vertices, cloud.points, cell);
  // NearestDistances gives distances only; match the point by a second pass
  // over the points within that distance of each vertex (few per cell).
  std::unordered_map<std::int64_t, std::vector<std::uint32_t>> grid;
  auto key = [&](const Eigen::Vector3f& p) {
    const auto x = static_cast<std::int64_t>(std::floor(p.x() / cell));
    const auto y = static_cast<std::int64_t>(std::floor(p.y() / cell));
    const auto z = static_cast<std::int64_t>(std::floor(p.z() / cell));
    return (x * 73856093LL) ^ (y * 19349663LL) ^ (z * 83492791LL);
  };
  for (std::size_t i = 0; i < cloud.size(); ++i)
    grid[key(cloud.points[i])].push_back(static_cast<std::uint32_t>(i));
  for (std::size_t v = 0; v < mesh.vertices.size(); ++v) {
    if (!std::isfinite(d[v])) continue;
    const Eigen::Vector3f& p = mesh.vertices[v];
    for (int dx = -1; dx <= 1 && nearest[v] == UINT32_MAX; ++dx)
      for (int dy = -1; dy <= 1 && nearest[v] == UINT32_MAX; ++dy)
        for (int dz = -1; dz <= 1 && nearest[v] == UINT32_MAX; ++dz) {
          auto it =
              grid.find(key(p + Eigen::Vector3f(static_cast<float>(dx), static_cast<float>(dy),
                                                static_cast<float>(dz)) *
                                    static_cast<float>(cell)));
          if (it == grid.end()) continue;
          for (std::uint32_t i : it->second)
            if ((cloud.points[i] - p).norm() <= d[v] + 1e-6f) {
              nearest[v] = i;
              break;
            }
        }
    if (nearest[v] != UINT32_MAX) mesh.colors[v] = cloud.colors[nearest[v]];
  }
}

}  // namespace

Result<MeshOutcome> BuildMapMesh(const PointSet& cloud,
                                 const std::vector<PosedImage>& views,
                                 const MeshOptions& options,
                                 const MeshProgress& progress) {
  const auto start = std::chrono::steady_clock::now();
  MeshOutcome out;
  if (progress) progress("surface", 0, 1);
  SOMKB_ASSIGN_OR_RETURN(TriangleMesh surface,
                         ReconstructSurface(cloud, views, options.surface, &out.surface));
  if (progress) progress("surface", 1, 1);
  bool colour = false;
  for (const auto& v : views) colour = colour || !v.rgb.empty();
  if (options.textured && colour) {
    if (progress) progress("texture", 0, 1);
    SOMKB_ASSIGN_OR_RETURN(out.mesh, TextureMesh(surface, views, options.texture, &out.texture));
    out.textured = true;
    if (progress) progress("texture", 1, 1);
  } else {
    ColourFromCloud(surface, cloud);
    out.mesh.mesh = std::move(surface);
  }
  out.bounds = out.mesh.mesh.Bounds();
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

TexturedMesh CutByBox(const TexturedMesh& in,
                      const Eigen::Isometry3d& T_world_box,
                      const Eigen::Vector3d& half_extents) {
  TexturedMesh out;
  const TriangleMesh& m = in.mesh;
  const Eigen::Isometry3d box_from_world = T_world_box.inverse();
  std::vector<std::uint32_t> remap(m.vertices.size(), UINT32_MAX);
  const bool textured = in.atlas_width > 0 && in.uvs.size() == m.vertices.size();
  const bool colours = m.colors.size() == m.vertices.size();
  for (const auto& f : m.faces) {
    const Eigen::Vector3d c =
        ((m.vertices[f[0]] + m.vertices[f[1]] + m.vertices[f[2]]) / 3).cast<double>();
    if (((box_from_world * c).cwiseAbs() - half_extents).maxCoeff() > 0) continue;
    std::array<std::uint32_t, 3> t{};
    for (int k = 0; k < 3; ++k) {
      if (remap[f[k]] == UINT32_MAX) {
        remap[f[k]] = static_cast<std::uint32_t>(out.mesh.vertices.size());
        out.mesh.vertices.push_back(m.vertices[f[k]]);
        if (colours) out.mesh.colors.push_back(m.colors[f[k]]);
        if (textured) out.uvs.push_back(in.uvs[f[k]]);
      }
      t[k] = remap[f[k]];
    }
    out.mesh.faces.push_back(t);
  }
  if (!textured || out.mesh.faces.empty()) {
    out.uvs.clear();
    return out;
  }
  // Crop the atlas to the texels the faces use (plus the charts' padding).
  Eigen::Vector2f lo = out.uvs.front(), hi = out.uvs.front();
  for (const auto& uv : out.uvs) {
    lo = lo.cwiseMin(uv);
    hi = hi.cwiseMax(uv);
  }
  const int x0 = std::max(0, static_cast<int>(std::floor(lo.x() * in.atlas_width)) - 2);
  const int y0 = std::max(0, static_cast<int>(std::floor(lo.y() * in.atlas_height)) - 2);
  const int x1 = std::min(in.atlas_width, static_cast<int>(std::ceil(hi.x() * in.atlas_width)) + 2);
  const int y1 =
      std::min(in.atlas_height, static_cast<int>(std::ceil(hi.y() * in.atlas_height)) + 2);
  out.atlas_width = std::max(1, x1 - x0);
  out.atlas_height = std::max(1, y1 - y0);
  out.atlas.resize(static_cast<std::size_t>(out.atlas_width) * out.atlas_height * 3);
  for (int y = 0; y < out.atlas_height; ++y)
    for (int x = 0; x < out.atlas_width; ++x) {
      const int sx = std::min(in.atlas_width - 1, x0 + x),
                sy = std::min(in.atlas_height - 1, y0 + y);
      const std::size_t s = (static_cast<std::size_t>(sy) * in.atlas_width + sx) * 3;
      const std::size_t d = (static_cast<std::size_t>(y) * out.atlas_width + x) * 3;
      for (int ch = 0; ch < 3; ++ch) out.atlas[d + ch] = in.atlas[s + ch];
    }
  for (auto& uv : out.uvs)
    uv = Eigen::Vector2f((uv.x() * in.atlas_width - x0) / out.atlas_width,
                         (uv.y() * in.atlas_height - y0) / out.atlas_height);
  return out;
}

Status WriteMapMesh(MeshOutcome& outcome, const std::string& dir) {
  SOMKB_ASSIGN_OR_RETURN(outcome.files, WriteMeshFiles(outcome.mesh, dir, "mesh"));
  return Status::Ok();
}

}  // namespace somkb::mapping
