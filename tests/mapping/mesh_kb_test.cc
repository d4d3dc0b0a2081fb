// SPDX-License-Identifier: BSD-3-Clause
//
// The mesh stage inside an import of a small simulated kitchen: files
// written, the mesh recorded on the map individual in the KB.
#include "somkb/mapping/mesh_kb.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "somkb/mapping/import.h"
#include "somkb/mapping/import_kb.h"
#include "somkb/reason/knowledge_base.h"
#include "test_util.h"

namespace somkb::mapping {
namespace {

namespace fs = std::filesystem;

TEST(MeshKbTest, ImportWithTheMeshStageWritesAndRecordsTheMesh) {
  test_support::TempDir dir("mesh_kb");
  auto so = test_support::SmallSimOptions(dir.path() / "capture", 160, 8, 3, 0);
  ASSERT_TRUE(sim::SimulateCapture(so).ok());
  ImportOptions o;
  o.interpret = false;
  o.mesh = true;
  o.meshing.surface.poisson_depth = 8;
  o.meshing.surface.target_triangles = 5000;
  o.out_dir = (dir.path() / "out").string();
  std::vector<std::string> stages;
  o.progress = [&](const ImportProgress& p) {
    if (stages.empty() || stages.back() != p.stage) stages.push_back(p.stage);
  };
  auto report = ImportCapture(so.out, o);
  ASSERT_TRUE(report.ok()) << report.status().message();
  ASSERT_TRUE(report->mesh.has_value());
  const MeshOutcome& m = *report->mesh;
  EXPECT_TRUE(m.textured);
  EXPECT_LE(m.mesh.mesh.faces.size(), 5000u);
  EXPECT_GT(m.mesh.mesh.faces.size(), 500u);
  EXPECT_LT(m.surface.before_decimation, m.surface.poisson_triangles);
  for (const char* f : {"mesh.glb", "mesh.obj", "mesh.mtl", "mesh_atlas.png", "mesh.ply"})
    EXPECT_TRUE(fs::exists(fs::path(o.out_dir) / f)) << f;
  EXPECT_NE(std::find(stages.begin(), stages.end(), "mesh surface"), stages.end());
  EXPECT_NE(std::find(stages.begin(), stages.end(), "mesh texture"), stages.end());

  auto kb = reason::KnowledgeBase::OpenMemory();
  ASSERT_TRUE(kb.ok());
  auto rec = RecordImport(**kb, *report, o);
  ASSERT_TRUE(rec.ok()) << rec.status().message();
  ASSERT_TRUE(RecordMapMesh(**kb, rec->map_iri, rec->capture_iri, m).ok());
  auto glb = (*kb)->AskAll("rdf_has(M, knowrob:pathToCadModel, P)");
  ASSERT_TRUE(glb.ok()) << glb.status();
  ASSERT_EQ(glb->size(), 1u);
  auto tri = (*kb)->AskAll(
      "rdf_has(M, knowrob:pathToCadModel, _), rdf_has(M, somkb:triangleCount, N), "
      "rdf_has(M, somkb:meshFromCapture, C), rdf_has(M, somkb:boundsMaxZ, Z)");
  ASSERT_TRUE(tri.ok()) << tri.status();
  EXPECT_EQ(tri->size(), 1u);

  // Not written (no glb) is an error, not a half record.
  MeshOutcome unwritten = m;
  unwritten.files = {};
  EXPECT_FALSE(RecordMapMesh(**kb, rec->map_iri, rec->capture_iri, unwritten).ok());
}

}  // namespace
}  // namespace somkb::mapping
