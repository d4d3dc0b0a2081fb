// SPDX-License-Identifier: BSD-3-Clause
//
// Recording an import in the knowledge base through the store: the capture
// and its parameters (A graph), the camera's pose at each view as a timed
// perception in the shape perceive/3 writes (S graph: SemanticMapPerception,
// objectActedOn, eventOccursAt RotationMatrix3D m00..m33, startTime
// timepoint_<secs>, latest/previousDetectionOfObject), and the registration
// quality (per view, and per pair incl. loops as somkb:RegistrationPair), so
// later stages and queries can refer to it. One transaction.
#pragma once

#include <string>
#include <vector>

#include "somkb/base/result.h"
#include "somkb/mapping/import.h"

namespace somkb::store {
class TripleStore;
}

namespace somkb::mapping {

// somkb's own vocabulary for captures (KnowRob has no capture terms).
inline constexpr const char* kSomkbOntology = "http://somkb.org/ontology#";

// What RecordImport wrote.
struct ImportRecord {
  std::string capture_iri;               // somkb:RgbdCapture_<name>
  std::string camera_iri;                // knowrob:Camera_<name>, the perceived object
  std::string map_iri;                   // knowrob:SemanticEnvironmentMap_<name>
  std::vector<std::string> perceptions;  // one per view, in view order
};

// Writes the import into the store in one transaction (all or nothing).
// `name` goes into the IRIs (default: the capture folder's name); when a
// capture of that name is already recorded, "_2", "_3"... is appended.
Result<ImportRecord> RecordImport(store::TripleStore& store,
                                  const ImportReport& report,
                                  const ImportOptions& options,
                                  std::string name = {});

}  // namespace somkb::mapping
