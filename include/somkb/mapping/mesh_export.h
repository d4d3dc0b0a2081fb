// SPDX-License-Identifier: BSD-3-Clause
//
// Export of a map mesh through assimp: binary glTF 2.0 (.glb, texture
// embedded), OBJ + MTL + PNG atlas, PLY with vertex colours; and reading a
// point cloud (PLY/PCD) for `somkb mesh`. assimp and PCL stay in the
// implementation.
#pragma once

#include <string>
#include <vector>

#include "somkb/base/result.h"
#include "somkb/mapping/preprocess.h"
#include "somkb/mapping/texture.h"

namespace somkb::mapping {

// The files WriteMeshFiles wrote.
struct MeshFiles {
  std::string glb, obj, mtl, png, ply;
  std::vector<std::string> all() const;
};

// Writes DIR/STEM.glb, DIR/STEM.obj (+ .mtl, and STEM_atlas.png when
// textured) and DIR/STEM.ply. A mesh without an atlas is written with its
// vertex colours (glb COLOR_0). Errors name the file.
Result<MeshFiles> WriteMeshFiles(const TexturedMesh& mesh,
                                 const std::string& dir,
                                 const std::string& stem = "mesh");

// Writes one binary glTF 2.0 file (texture embedded, or vertex colours).
Status WriteGlb(const TexturedMesh& mesh, const std::string& path);

// Encodes an RGB image as PNG (OpenCV).
Result<std::vector<unsigned char>> EncodePng(const std::vector<std::uint8_t>& rgb,
                                             int width,
                                             int height);

// Reads a point cloud from .ply or .pcd (PCL), with normals and colours when
// the file has them. Errors name the file and what is wrong.
Result<PointSet> ReadPointCloud(const std::string& path);

// Reads the triangles of a mesh file (PLY/OBJ/glb..., through assimp), for
// tests and drivers that check what was written.
Result<TriangleMesh> ReadMeshFile(const std::string& path);

}  // namespace somkb::mapping
