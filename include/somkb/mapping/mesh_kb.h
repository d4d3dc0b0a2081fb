// SPDX-License-Identifier: BSD-3-Clause
//
// Recording the map's mesh in the knowledge base (som::Writer): the map
// individual gets knowrob:pathToCadModel -> the glb, somkb:meshFile -> the
// OBJ and PLY, somkb:triangleCount, somkb:textured, its bounds
// (somkb:boundsMinX..boundsMaxZ, S graph) and somkb:meshFromCapture -> the
// import's capture.
#pragma once

#include <string>
#include <vector>

#include "somkb/base/result.h"
#include "somkb/base/status.h"
#include "somkb/mapping/interpret.h"
#include "somkb/mapping/interpret_kb.h"
#include "somkb/mapping/mesh.h"

namespace somkb::reason {
class KnowledgeBase;
}
namespace somkb::som {
class Writer;
}

namespace somkb::mapping {

// The statements into `w`; InvalidArgument when the mesh was not written
// (no glb path) or its bounds are empty.
Status WriteMapMeshRecord(som::Writer& w,
                          const std::string& map_iri,
                          const std::string& capture_iri,
                          const MeshOutcome& mesh);

// A map object's own mesh (cut from the map's): knowrob:pathToCadModel ->
// its glb and somkb:triangleCount.
struct ObjectMesh {
  std::string object_iri;
  std::string glb;
  std::size_t triangles = 0;
};
void WriteObjectMeshRecord(som::Writer& w, const ObjectMesh& mesh);

// Cuts the map mesh by the boxes of the interpreted fronts and cabinets
// (their IRIs from `record`, in the same order) and writes DIR/<local name>.glb
// for each that has faces.
Result<std::vector<ObjectMesh>> WriteObjectMeshes(const SemanticMap& map,
                                                  const MapRecord& record,
                                                  const TexturedMesh& mesh,
                                                  const std::string& dir);

// WriteMapMeshRecord and the objects' records as one durable transaction.
Status RecordMapMesh(reason::KnowledgeBase& kb,
                     const std::string& map_iri,
                     const std::string& capture_iri,
                     const MeshOutcome& mesh,
                     const std::vector<ObjectMesh>& objects = {});

}  // namespace somkb::mapping
