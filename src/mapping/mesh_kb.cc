// SPDX-License-Identifier: BSD-3-Clause
//
// The map's mesh into the KB through som::Writer (see mesh_kb.h).
#include "somkb/mapping/mesh_kb.h"

#include <filesystem>

#include "somkb/reason/knowledge_base.h"
#include "somkb/som/vocabulary.h"
#include "somkb/som/writer.h"

namespace somkb::mapping {
namespace v = som::vocab;
using store::Term;

Status WriteMapMeshRecord(som::Writer& w,
                          const std::string& map_iri,
                          const std::string& capture_iri,
                          const MeshOutcome& mesh) {
  if (mesh.files.glb.empty())
    return InvalidArgumentError("mesh record: the mesh was not written (no --out folder?)");
  if (mesh.bounds.isEmpty())
    return InvalidArgumentError("mesh record: the mesh has no faces, so no bounds");
  auto absolute = [](const std::string& p) {
    std::error_code ec;
    const auto a = std::filesystem::absolute(p, ec);
    return ec ? p : a.lexically_normal().string();
  };
  w.CadModel(map_iri, absolute(mesh.files.glb));
  for (const std::string* f : {&mesh.files.obj, &mesh.files.ply})
    if (!f->empty()) w.Value(map_iri, v::kSomkbMeshFile, Term::Literal(absolute(*f)));
  w.Value(map_iri, v::kSomkbTriangleCount,
          Term::Integer(static_cast<std::int64_t>(mesh.mesh.mesh.faces.size())));
  w.Value(map_iri, v::kSomkbTextured, Term::Boolean(mesh.textured));
  if (!capture_iri.empty()) w.Relation(map_iri, v::kSomkbMeshFromCapture, capture_iri);
  const Eigen::Vector3d lo = mesh.bounds.min(), hi = mesh.bounds.max();
  const std::string_view keys[6] = {v::kSomkbBoundsMinX, v::kSomkbBoundsMinY, v::kSomkbBoundsMinZ,
                                    v::kSomkbBoundsMaxX, v::kSomkbBoundsMaxY, v::kSomkbBoundsMaxZ};
  const double values[6] = {lo.x(), lo.y(), lo.z(), hi.x(), hi.y(), hi.z()};
  for (int i = 0; i < 6; ++i)
    w.Value(map_iri, keys[i], Term::Double(values[i]), som::Graph::kSpatial);
  return Status::Ok();
}

void WriteObjectMeshRecord(som::Writer& w, const ObjectMesh& mesh) {
  std::error_code ec;
  const auto a = std::filesystem::absolute(mesh.glb, ec);
  w.CadModel(mesh.object_iri, ec ? mesh.glb : a.lexically_normal().string());
  w.Value(mesh.object_iri, v::kSomkbTriangleCount,
          Term::Integer(static_cast<std::int64_t>(mesh.triangles)));
}

Result<std::vector<ObjectMesh>> WriteObjectMeshes(const SemanticMap& map,
                                                  const MapRecord& record,
                                                  const TexturedMesh& mesh,
                                                  const std::string& dir) {
  struct Piece {
    std::string iri;
    Eigen::Isometry3d pose;
    Eigen::Vector3d half;
  };
  std::vector<Piece> pieces;
  // A front's box: its rectangle, 2 cm around, and 6 cm either side of its
  // face so that the handle is part of it.
  for (std::size_t i = 0; i < map.fronts.size() && i < record.fronts.size(); ++i) {
    const Front& f = map.fronts[i];
    pieces.push_back({record.fronts[i], f.T_world_front,
                      Eigen::Vector3d(f.width / 2 + 0.02, f.height / 2 + 0.02, 0.06)});
  }
  for (std::size_t i = 0; i < map.cabinets.size() && i < record.cabinets.size(); ++i) {
    const Cabinet& c = map.cabinets[i];
    pieces.push_back(
        {record.cabinets[i], c.T_world_box, c.size / 2 + Eigen::Vector3d::Constant(0.02)});
  }
  std::vector<ObjectMesh> out;
  if (pieces.empty()) return out;
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (!std::filesystem::is_directory(dir))
    return IOError(dir + ": cannot create the folder for the objects' meshes");
  for (const Piece& p : pieces) {
    const TexturedMesh cut = CutByBox(mesh, p.pose, p.half);
    if (cut.mesh.faces.empty()) continue;
    const std::string path =
        (std::filesystem::path(dir) / (std::string(v::LocalName(p.iri)) + ".glb")).string();
    SOMKB_RETURN_IF_ERROR(WriteGlb(cut, path));
    out.push_back({p.iri, path, cut.mesh.faces.size()});
  }
  return out;
}

Status RecordMapMesh(reason::KnowledgeBase& kb,
                     const std::string& map_iri,
                     const std::string& capture_iri,
                     const MeshOutcome& mesh,
                     const std::vector<ObjectMesh>& objects) {
  return kb.Record([&](som::Writer& w) {
    SOMKB_RETURN_IF_ERROR(WriteMapMeshRecord(w, map_iri, capture_iri, mesh));
    for (const ObjectMesh& o : objects) WriteObjectMeshRecord(w, o);
    return Status::Ok();
  });
}

}  // namespace somkb::mapping
