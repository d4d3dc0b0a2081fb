// SPDX-License-Identifier: BSD-3-Clause
//
// Export of a textured mesh: glb (validated by the Khronos validator when
// node is installed), OBJ+MTL+PNG and PLY read back with their triangles.
#include "somkb/mapping/mesh_export.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "mesh_test_util.h"
#include "somkb/mapping/import.h"
#include "test_util.h"

namespace somkb::mapping {
namespace {

// Two textured triangles of a unit square with a 4x4 atlas.
TexturedMesh Square() {
  TexturedMesh t;
  t.mesh.vertices = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  t.mesh.faces = {{0, 1, 2}, {0, 2, 3}};
  t.mesh.colors = {{255, 0, 0}, {0, 255, 0}, {0, 0, 255}, {255, 255, 255}};
  t.uvs = {{0.1f, 0.1f}, {0.9f, 0.1f}, {0.9f, 0.9f}, {0.1f, 0.9f}};
  t.atlas_width = t.atlas_height = 4;
  for (int i = 0; i < 16; ++i)
    t.atlas.insert(t.atlas.end(), {200, static_cast<uint8_t>(i * 16), 50});
  return t;
}

TEST(MeshExportTest, WritesGlbObjPlyThatReadBack) {
  test_support::TempDir dir("mesh_export");
  auto files = WriteMeshFiles(Square(), dir.path().string(), "map");
  ASSERT_TRUE(files.ok()) << files.status().message();
  for (const auto& f : files->all()) EXPECT_TRUE(std::filesystem::exists(f)) << f;
  EXPECT_FALSE(files->png.empty());
  EXPECT_FALSE(files->mtl.empty());
  // assimp 5.2 reads its own binary PLY back without faces: check the header.
  std::ifstream ply(files->ply, std::ios::binary);
  std::string head(400, '\0');
  ply.read(head.data(), 400);
  EXPECT_NE(head.find("element face 2"), std::string::npos);
  EXPECT_NE(head.find("property uchar red"), std::string::npos);
  for (const std::string& f : {files->glb, files->obj}) {
    auto back = ReadMeshFile(f);
    ASSERT_TRUE(back.ok()) << back.status().message();
    EXPECT_EQ(back->faces.size(), 2u) << f;
    EXPECT_NEAR(back->Area(), 1.0, 1e-5) << f;
  }
  std::ifstream mtl(files->mtl);
  std::string text((std::istreambuf_iterator<char>(mtl)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("map_atlas.png"), std::string::npos) << text;
}

TEST(MeshExportTest, GlbPassesTheKhronosValidator) {
  const std::filesystem::path script =
      std::filesystem::path(SOMKB_SOURCE_DIR) / "tools/node/validate_gltf.js";
  const std::filesystem::path module =
      std::filesystem::path(SOMKB_SOURCE_DIR) / "tools/node/node_modules/gltf-validator";
  if (std::system("node --version > /dev/null 2>&1") != 0)
    GTEST_SKIP() << "node is not installed (tools/bootstrap installs it with npm)";
  if (!std::filesystem::exists(module))
    GTEST_SKIP()
        << "gltf-validator is not installed: run tools/bootstrap (npm install in tools/node)";
  test_support::TempDir dir("mesh_validate");
  for (bool textured : {true, false}) {
    TexturedMesh t = Square();
    if (!textured) {
      t.atlas_width = t.atlas_height = 0;
      t.atlas.clear();
      t.uvs.clear();
    }
    auto files = WriteMeshFiles(t, dir.path().string(), textured ? "textured" : "coloured");
    ASSERT_TRUE(files.ok()) << files.status().message();
    const std::string log = (dir.path() / "validator.txt").string();
    const int rc =
        std::system(("node " + script.string() + " " + files->glb + " > " + log + " 2>&1").c_str());
    std::ifstream in(log);
    std::string report((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_EQ(rc, 0) << report;
    EXPECT_NE(report.find("errors 0"), std::string::npos) << report;
  }
}

TEST(MeshExportTest, BadMeshesAndCloudsAreClearErrors) {
  test_support::TempDir dir("mesh_bad");
  TexturedMesh t = Square();
  t.mesh.faces.push_back({0, 1, 7});
  auto files = WriteMeshFiles(t, dir.path().string());
  ASSERT_FALSE(files.ok());
  EXPECT_NE(files.status().message().find("does not exist"), std::string::npos);
  EXPECT_FALSE(WriteMeshFiles(TexturedMesh{}, dir.path().string()).ok());
  const auto junk = dir.path() / "junk.ply";
  std::ofstream(junk)
      << "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nend_header\n1\n";
  auto cloud = ReadPointCloud(junk.string());
  EXPECT_FALSE(cloud.ok());
  EXPECT_NE(cloud.status().message().find("junk.ply"), std::string::npos);
  EXPECT_EQ(ReadPointCloud((dir.path() / "missing.ply").string()).status().code(),
            StatusCode::kNotFound);
}

TEST(MeshExportTest, ImportsCloudPlyWithNormals) {
  test_support::TempDir dir("mesh_cloud");
  PointSet c;
  for (int i = 0; i < 50; ++i) {
    c.points.push_back({i * 0.01f, 0, 0});
    c.normals.push_back(Eigen::Vector3f::UnitZ());
    c.colors.push_back({10, 20, 30});
  }
  const std::string path = (dir.path() / "c.ply").string();
  ASSERT_TRUE(WritePly(path, c).ok());
  auto back = ReadPointCloud(path);
  ASSERT_TRUE(back.ok()) << back.status().message();
  EXPECT_EQ(back->size(), 50u);
  ASSERT_TRUE(back->has_normals());
  EXPECT_NEAR(back->normals[7].z(), 1.0f, 1e-6);
  ASSERT_TRUE(back->has_colors());
  EXPECT_EQ(back->colors[3][1], 20);
}

}  // namespace
}  // namespace somkb::mapping
