// SPDX-License-Identifier: BSD-3-Clause
//
// The mesh stage of an import (and of `somkb mesh`): surface (surface.h)
// from the merged oriented cloud, trimmed by the registered views' depth,
// textured from their colour (texture.h), written as glb/OBJ/PLY
// (mesh_export.h). Without views the mesh gets vertex colours from the cloud.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "somkb/base/result.h"
#include "somkb/mapping/mesh_export.h"
#include "somkb/mapping/surface.h"
#include "somkb/mapping/texture.h"

namespace somkb::mapping {

// Options of the mesh stage.
struct MeshOptions {
  SurfaceOptions surface;
  TextureOptions texture;
  bool textured = true;  // bake an atlas when views with colour are given
};

// What the mesh stage made.
struct MeshOutcome {
  TexturedMesh mesh;  // atlas empty when untextured
  SurfaceReport surface;
  TextureReport texture;
  bool textured = false;
  Eigen::AlignedBox3d bounds;
  double seconds = 0;
  MeshFiles files;  // filled by WriteMapMesh
};

// Progress of the stage: "surface", "texture" with done/total.
using MeshProgress =
    std::function<void(const std::string& stage, std::size_t done, std::size_t total)>;

// Builds the mesh; views may be empty (no carving, vertex colours from the cloud).
Result<MeshOutcome> BuildMapMesh(const PointSet& cloud,
                                 const std::vector<PosedImage>& views,
                                 const MeshOptions& options,
                                 const MeshProgress& progress = nullptr);

// The faces of `mesh` whose centroid lies in the box (centre and axes
// T_world_box, half extents), with the part of the atlas they use cropped out
// (a front's or a cabinet's own mesh); no faces when none is inside.
TexturedMesh CutByBox(const TexturedMesh& mesh,
                      const Eigen::Isometry3d& T_world_box,
                      const Eigen::Vector3d& half_extents);

// Writes DIR/mesh.glb, .obj (+ .mtl, mesh_atlas.png), .ply and fills outcome.files.
Status WriteMapMesh(MeshOutcome& outcome, const std::string& dir);

}  // namespace somkb::mapping
