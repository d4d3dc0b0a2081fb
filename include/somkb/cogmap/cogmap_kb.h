// SPDX-License-Identifier: BSD-3-Clause
//
// The cognitive map in the knowledge base. RecordCogMap asserts a mapper's
// places, doors, objects and visits in KnowRob's vocabulary (places typed
// Office / Corridor / Kitchen / RoomInAConstruction / Place, doors Door,
// objects by their KnowRob class) with the probabilistic parts in somkb's
// namespace (category hypotheses with confidences, existence beliefs as
// somkb:confidence, position covariances, match scores); poses are timed
// perceptions, so current_object_pose/2 answers for places (their reference
// frame), doors and objects.
//
// RegisterCogmapExtension adds, to every KB opened afterwards:
//   place_category(Place, Category, P)   category hypotheses, best first
//   recognised_place(Visit, Known, Score) visits recognised as a known place
//   doors_between(P1, P2, Doors)         the doors joining two places (sorted)
//   objects_in_place(Place, Objects)     the objects of a place (sorted; the
//                                        graph's door nodes are its Doors)
//   place_of(Object, Place)
// Every knowrob:SemanticEnvironmentMap (the SOM+ kitchen map) is a place too,
// derived at query time: category kitchen with P = 1 (a SOM+ map is of a
// kitchen), its describedInMap objects its objects. Deriving it keeps one
// copy of the kitchen and lets a map imported after the cognitive map join it.
//
// Thread safety: RecordCogMap writes through KnowledgeBase::Record (serialized);
// registering is guarded by reason's registry.
#pragma once

#include <string>

#include "somkb/base/result.h"
#include "somkb/base/status.h"
#include "somkb/cogmap/mapper.h"
#include "somkb/reason/knowledge_base.h"

namespace somkb::cogmap {

struct CogMapRecord {
  std::string map;  // IRI of the somkb:CognitiveMap individual
  int places = 0;
  int doors = 0;
  int objects = 0;
  int visits = 0;
  int relations = 0;          // somkb:ObjectRelation individuals (pairs of objects)
  std::string kitchen_map;    // the SOM+ map joined to the floor ("" none)
  std::string kitchen_place;  // the kitchen place it describes ("" none)
};

struct RecordOptions {
  // The SOM+ map (knowrob:SemanticEnvironmentMap) to join to the floor when
  // the run has a door into a kitchen place: "" takes the KB's only one (none
  // is joined when the KB holds several; name one). The kitchen place with
  // the strongest kitchen belief among those with a door is the one.
  std::string kitchen_map;
};

// Asserts `mapper`'s map as one transaction; `label` names the map (e.g. the
// log's file name). Each call records a new CognitiveMap (fresh IRIs).
// Relations between the objects of a place become somkb:ObjectRelation
// individuals (distance, azimuth, elevation, their covariance, Bel2 as
// somkb:confidence). The kitchen place's doors also connect the SOM+ map
// (see RecordOptions), which becomes somkb:describedBy of that place, so
// doors_between/3 leads from the corridor into the SOM+ kitchen.
Result<CogMapRecord> RecordCogMap(reason::KnowledgeBase& kb,
                                  const CogMapper& mapper,
                                  const std::string& label,
                                  const RecordOptions& options = {});

// The KnowRob class of a recogniser's object type ("mug" -> knowrob:DrinkingMug);
// types KnowRob has no class for get one in somkb's namespace (somkb:Copier).
std::string ObjectClass(const std::string& type);
// The KnowRob class of a place category ("" -> knowrob:Place).
std::string PlaceClass(const std::string& category);

// Registers the predicates above (idempotent).
Status RegisterCogmapExtension();

}  // namespace somkb::cogmap
