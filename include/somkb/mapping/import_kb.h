// SPDX-License-Identifier: BSD-3-Clause
//
// Recording an import in the knowledge base through its API: the capture
// and its parameters (A graph), the camera's pose at each view as a timed
// perception in the shape perceive/3 writes (S graph: SemanticMapPerception,
// objectActedOn, eventOccursAt RotationMatrix3D m00..m33, startTime
// timepoint_<secs>, latest/previousDetectionOfObject), and the registration
// quality (per view, and per pair incl. loops as somkb:RegistrationPair), so
// later stages and queries can refer to it. Written with som::Writer, applied
// as one durable transaction by KnowledgeBase::Record.
#pragma once

#include <string>
#include <vector>

#include "somkb/base/result.h"
#include "somkb/mapping/import.h"
#include "somkb/som/vocabulary.h"

namespace somkb::reason {
class KnowledgeBase;
}
namespace somkb::som {
class Writer;
}

namespace somkb::mapping {

// somkb's own vocabulary for captures (KnowRob has no capture terms); the
// IRIs are in som/vocabulary.h.
inline constexpr std::string_view kSomkbOntology = som::vocab::kSomkb;

// What RecordImport wrote.
struct ImportRecord {
  std::string capture_iri;               // somkb:RgbdCapture_<name>
  std::string camera_iri;                // knowrob:Camera_<name>, the perceived object
  std::string map_iri;                   // knowrob:SemanticEnvironmentMap_<name>
  std::vector<std::string> perceptions;  // one per view, in view order
};

// Writes the import into the KB in one transaction (all or nothing).
// `name` goes into the IRIs (default: the capture folder's name); when a
// capture of that name is already recorded, "_2", "_3"... is appended.
Result<ImportRecord> RecordImport(reason::KnowledgeBase& kb,
                                  const ImportReport& report,
                                  const ImportOptions& options,
                                  std::string name = {});

// The statements of RecordImport into `w` (for a caller that batches the
// import with more, e.g. interpretation); fills *record. InvalidArgument for
// a report whose poses or times are not usable.
Status WriteImport(som::Writer& w,
                   const ImportReport& report,
                   const ImportOptions& options,
                   std::string name,
                   ImportRecord* record);

}  // namespace somkb::mapping
