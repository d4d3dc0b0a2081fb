// SPDX-License-Identifier: BSD-3-Clause
//
// The interpreted Semantic Object Map (interpret.h) asserted into the KB in
// KnowRob's semantic-map form, so map_root_objects/2, map_child_objects/2,
// object_extents/4, rdfs_individual_of/2 and the spatial relations read
// it unchanged: cabinets (knowrob:Cupboard or Cabinet-PieceOfFurniture),
// their fronts (knowrob:Drawer / knowrob:Door) as properPhysicalParts, the
// fronts' knowrob:Handle parts, hinged / prismatic joint hypotheses, support
// planes (knowrob:CounterTop / Table-PieceOfFurniture), the objects standing
// on them (knowrob:Cup / Bottle / DinnerPlate / HumanScaleObject; on_Physical
// of their support follows from the boxes), the room frame as a map
// transform, and somkb:confidence / somkb:evidence (which views).
//
// Boxes use KnowRob's object axes: x = depth (out of the front), y = width,
// z = height. A drawer's box reaches behind its front by the cabinet's depth,
// so that what lies in the drawer is in_ContGeneric of it.
//
// Re-recording the same kitchen: an object whose box overlaps an object of
// the same class already in the KB (IoU above RecordMapOptions::match_iou)
// gets a new timed perception instead of a second individual; objects on
// supports are matched by class and centre distance (object_match_distance).
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "somkb/base/result.h"
#include "somkb/mapping/interpret.h"

namespace somkb::reason {
class KnowledgeBase;
}

namespace somkb::mapping {

// How RecordSemanticMap writes.
struct RecordMapOptions {
  double match_iou = 0.3;        // an existing object of the class with IoU above is the same
  double drawer_depth = 0.45;    // m; a drawer's box depth when its cabinet is unknown
  double door_thickness = 0.02;  // m; a door is a board on the cabinet's face
  double top_thickness = 0.03;   // m; a counter top / table top box under its plane
  // m; an object on a support is the existing one of its class within this
  // distance (or half its footprint, whichever is larger)
  double object_match_distance = 0.04;
  // Evidence of each view (e.g. ImportRecord::perceptions, in view order):
  // an object's somkb:evidence are the views that saw its plane. When empty,
  // `capture` (if set) is the evidence of every object.
  std::vector<std::string> view_evidence;
  std::string capture;
  std::string name;  // stem of fresh IRIs (e.g. the capture's name); default "map"
};

// What RecordSemanticMap wrote. The IRI vectors run parallel to the map's
// (empty string: not asserted, e.g. a front without a usable size).
struct MapRecord {
  std::string map_iri;
  std::string room_transform;         // the somkb:Transform of the room frame
  std::vector<std::string> cabinets;  // SemanticMap::cabinets
  std::vector<std::string> fronts;    // SemanticMap::fronts
  std::vector<std::string> handles;   // SemanticMap::handles
  std::vector<std::string> supports;  // one per support plane, in plane order
  // SemanticMap::objects, and the support IRI each of them stands on.
  std::vector<std::string> surface_objects;
  std::vector<std::string> surface_object_supports;
  std::vector<std::string> joints;  // joints asserted for new fronts
  std::size_t created = 0;          // new individuals
  std::size_t reperceived = 0;      // existing individuals given a new perception
  std::size_t objects() const { return created + reperceived; }
};

// Asserts `map` (poses in the world frame = the map frame of `map_iri`) at
// `time` seconds in one transaction through kb.Record. InvalidArgument for
// an empty map IRI, a non-finite time or pose.
Result<MapRecord> RecordSemanticMap(reason::KnowledgeBase& kb,
                                    const SemanticMap& map,
                                    std::string_view map_iri,
                                    double time,
                                    const RecordMapOptions& options = {});

// The built map as the KB holds it (what queries see, for the evaluator):
// fronts (knowrob:Drawer / knowrob:Door; an appliance front by its label),
// handles, cabinets and the objects on supports (by their asserted class)
// at their latest perception, in the map frame; support planes as boxes.
// The KB keeps no other planes and no specular flag.
Result<SemanticMap> ReadSemanticMap(const reason::KnowledgeBase& kb);

// The camera poses RecordImport wrote (every camera of every recorded
// capture), as (time s, world_from_camera) in time order.
Result<std::vector<std::pair<double, Eigen::Isometry3d>>> ReadCameraTrajectory(
    const reason::KnowledgeBase& kb);

}  // namespace somkb::mapping
