// SPDX-License-Identifier: BSD-3-Clause
//
// The cognitive map asserted through the som writer, and its predicates.
#include "somkb/cogmap/cogmap_kb.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "somkb/reason/extension.h"
#include "somkb/som/vocabulary.h"

namespace somkb::cogmap {
namespace {

namespace v = som::vocab;

// The predicates read what RecordCogMap writes (IRIs spelt out: rule text
// has no access to vocabulary.h; the test checks both ends agree). Places
// enumerate through somkb:placeInMap, the kitchen maps through their type.
constexpr const char* kRules = R"PL(
somkb_cogmap_place(P) :-
    rdf_has(P, 'http://somkb.org/ontology#placeInMap', _).

somkb_kitchen_map(M) :-
    rdf_has(M, 'http://www.w3.org/1999/02/22-rdf-syntax-ns#type',
            'http://knowrob.org/kb/knowrob.owl#SemanticEnvironmentMap').

somkb_number(L, N) :-
    strip_literal_type(L, A),
    ( number(A) -> N = A ; atom_number(A, N) ).

place_category(P, C, B) :-
    somkb_cogmap_place(P),
    findall(B0-C0,
            ( rdf_has(P, 'http://somkb.org/ontology#categoryHypothesis', H),
              rdf_has(H, 'http://somkb.org/ontology#category', CL),
              strip_literal_type(CL, C0),
              rdf_has(H, 'http://somkb.org/ontology#confidence', BL),
              somkb_number(BL, B0)
            ),
            Hs),
    sort(1, @>=, Hs, Best),
    member(B-C, Best).
place_category(M, kitchen, 1.0) :-
    somkb_kitchen_map(M).

recognised_place(V, K, S) :-
    rdf_has(V, 'http://somkb.org/ontology#recognised', R),
    strip_literal_type(R, true),
    rdf_has(V, 'http://somkb.org/ontology#bestMatch', K),
    rdf_has(V, 'http://somkb.org/ontology#matchScore', SL),
    somkb_number(SL, S).

somkb_door_of(D, P) :-
    rdf_has(D, 'http://somkb.org/ontology#connectsPlace', P).

% A kitchen place and the SOM+ map describing it are one room: the door into
% it connects both, but does not join them to each other.
somkb_same_place(P, M) :-
    rdf_has(P, 'http://somkb.org/ontology#describedBy', M).
somkb_same_place(M, P) :-
    rdf_has(P, 'http://somkb.org/ontology#describedBy', M).

% knowrob:'X' written in a query is a term, not the IRI atom the doors
% connect: compare the expanded form.
somkb_iri(X, X) :- var(X), !.
somkb_iri(X, I) :- rdf_global_id(X, I).

doors_between(P1In, P2In, Doors) :-
    somkb_iri(P1In, P1),
    somkb_iri(P2In, P2),
    ( nonvar(P1) -> true ; ( somkb_cogmap_place(P1) ; somkb_kitchen_map(P1) ) ),
    findall(D-P, ( somkb_door_of(D, P1), somkb_door_of(D, P), P \== P1,
                   \+ somkb_same_place(P1, P) ), Links),
    findall(P, member(_-P, Links), Ps0),
    sort(Ps0, Ps),
    member(P2, Ps),
    findall(D, member(D-P2, Links), Ds0),
    sort(Ds0, Doors).

objects_in_place(P, Objects) :-
    somkb_cogmap_place(P),
    findall(O, rdf_has(O, 'http://somkb.org/ontology#inPlace', P), Os),
    sort(Os, Objects).
objects_in_place(M, Objects) :-
    somkb_kitchen_map(M),
    findall(O, rdf_has(O, 'http://knowrob.org/kb/knowrob.owl#describedInMap', M), Os),
    sort(Os, Objects).

place_of(O, P) :-
    rdf_has(O, 'http://somkb.org/ontology#inPlace', P).
place_of(O, M) :-
    rdf_has(O, 'http://knowrob.org/kb/knowrob.owl#describedInMap', M),
    somkb_kitchen_map(M).
)PL";

std::string Capitalised(const std::string& s) {
  std::string out;
  bool up = true;
  for (char c : s) {
    if (c == '_' || c == '-' || c == ' ') {
      up = true;
      continue;
    }
    out += up ? static_cast<char>(std::toupper(static_cast<unsigned char>(c))) : c;
    up = false;
  }
  return out;
}

// A place frame (planar pose) as a map pose, z up.
Eigen::Isometry3d Pose3(const Pose2& p, double z = 0) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(p.theta, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(p.x, p.y, z);
  return T;
}

std::string CovarianceText(const Eigen::Matrix3d& P) {
  char buf[200];
  std::snprintf(buf, sizeof buf, "%.9g %.9g %.9g %.9g %.9g %.9g", P(0, 0), P(0, 1), P(0, 2),
                P(1, 1), P(1, 2), P(2, 2));
  return buf;
}

std::string Point(som::Writer& w, const std::string& stem, const Eigen::Vector2d& p) {
  const std::string iri = w.FreshIri(v::kKnowrob, stem);
  w.Individual(iri, v::kPoint3D);
  w.Value(iri, v::kXCoord, store::Term::Double(p.x()));
  w.Value(iri, v::kYCoord, store::Term::Double(p.y()));
  w.Value(iri, v::kZCoord, store::Term::Double(0));
  return iri;
}

}  // namespace

std::string ObjectClass(const std::string& type) {
  // KnowRob's classes where knowrob.owl has one for the paper's objects.
  static const std::map<std::string, std::string> kKnowrobClass = {
      {"mug", "DrinkingMug"},
      {"table", "Table-PieceOfFurniture"},
      {"chair", "Chair-PieceOfFurniture"},
      {"book", "BookCopy"},
      {"shelf", "ShelfInABuilding"},
      {"tea", "Tea-Beverage"},
      {"carton", "WaxedCardboardCarton"},
      {"elrob", "Robot"},
      {"door", "Door"}};
  auto it = kKnowrobClass.find(type);
  if (it != kKnowrobClass.end()) return v::Knowrob(it->second);
  return v::Somkb(Capitalised(type));
}

std::string PlaceClass(const std::string& category) {
  if (category == "office") return v::Knowrob("Office");
  if (category == "corridor") return v::Knowrob("Corridor");
  if (category == "kitchen") return v::Knowrob("Kitchen");
  if (category.empty()) return std::string(v::kPlace);
  return std::string(v::kRoomInAConstruction);
}

namespace {

// The SOM+ map to join (see RecordOptions); "" when none applies.
Result<std::string> KitchenMap(const reason::KnowledgeBase& kb, const RecordOptions& options) {
  if (!options.kitchen_map.empty()) return options.kitchen_map;
  auto maps = kb.AskAll("rdf_has(M, '" + std::string(v::kRdfType) + "', '" +
                        std::string(v::kSemanticEnvironmentMap) + "')");
  if (!maps.ok()) return maps.status();
  std::vector<std::string> iris;
  for (const reason::Solution& s : *maps) {
    for (const reason::Binding& b : s.bindings) {
      if (b.name == "M") iris.push_back(b.value.text);
    }
  }
  std::sort(iris.begin(), iris.end());
  iris.erase(std::unique(iris.begin(), iris.end()), iris.end());
  return iris.size() == 1 ? iris[0] : std::string();
}

// The kitchen place the SOM+ map describes: the strongest kitchen belief
// among the kitchen places with a door; null when there is none.
const Place* KitchenPlace(const CogMapper& mapper) {
  const Place* best = nullptr;
  for (const Place& p : mapper.places()) {
    if (p.category != "kitchen" || p.doors.empty()) continue;
    if (best == nullptr || p.category_belief > best->category_belief) best = &p;
  }
  return best;
}

}  // namespace

Result<CogMapRecord> RecordCogMap(reason::KnowledgeBase& kb,
                                  const CogMapper& mapper,
                                  const std::string& label,
                                  const RecordOptions& options) {
  CogMapRecord rec;
  const Place* kitchen = KitchenPlace(mapper);
  std::string kitchen_map;
  if (kitchen != nullptr) {
    Result<std::string> m = KitchenMap(kb, options);
    if (!m.ok()) return m.status();
    kitchen_map = *m;
  }
  // Poses are perceptions at the time the map was complete (the last scan).
  double time = 0;
  for (const VisitRecord& vr : mapper.visits()) time = std::max(time, vr.t_end);
  const Status st = kb.Record([&](som::Writer& w) -> Status {
    rec = CogMapRecord{};
    rec.map = w.FreshIri(v::kSomkb, "CognitiveMap_" + label);
    w.Individual(rec.map, v::kSomkbCognitiveMap, label);
    std::map<int, std::string> place_iri, door_iri;
    for (const Place& p : mapper.places()) {
      const std::string iri = w.FreshIri(v::kKnowrob, "Place_P" + std::to_string(p.id));
      place_iri[p.id] = iri;
      w.Individual(iri, PlaceClass(p.category), "P" + std::to_string(p.id));
      w.Relation(iri, v::kSomkbPlaceInMap, rec.map);
      if (!p.category.empty()) {
        w.Value(iri, v::kSomkbPlaceCategory, store::Term::Literal(p.category));
      }
      w.Value(iri, v::kSomkbVisitCount, store::Term::Integer(p.visits));
      for (const auto& [category, belief] : p.category_beliefs) {
        const std::string h =
            w.FreshIri(v::kSomkb, std::string(v::LocalName(iri)) + "_" + category);
        w.Individual(h, v::kSomkbCategoryHypothesis);
        w.Relation(iri, v::kSomkbHasCategoryHypothesis, h);
        w.Value(h, v::kSomkbCategory, store::Term::Literal(category));
        if (Status s = w.Confidence(h, belief); !s.ok()) return s;
      }
      // The place's reference frame (at its door end) is the place's pose.
      if (auto r = w.Perception(iri, Pose3(p.reference), time); !r.ok()) return r.status();
      ++rec.places;
    }
    for (const Door& d : mapper.doors()) {
      const std::string iri = w.FreshIri(v::kKnowrob, "Door_D" + std::to_string(d.id));
      door_iri[d.id] = iri;
      w.Individual(iri, v::kDoor, "D" + std::to_string(d.id));
      w.Value(iri, v::kWidthOfObject, store::Term::Double(d.width));
      const Eigen::Vector2d along = (d.b - d.a).normalized();
      // x across the doorway (towards side 1, right of a -> b), y along it.
      const Pose2 pose{d.Centre().x(), d.Centre().y(), std::atan2(-along.x(), along.y())};
      if (auto r = w.Perception(iri, Pose3(pose, 1.0), time); !r.ok()) return r.status();
      w.Relation(iri, v::kSomkbDoorEndA, Point(w, std::string(v::LocalName(iri)) + "_a", d.a));
      w.Relation(iri, v::kSomkbDoorEndB, Point(w, std::string(v::LocalName(iri)) + "_b", d.b));
      for (int side = 0; side < 2; ++side) {
        auto it = place_iri.find(d.places[side]);
        if (it == place_iri.end()) continue;
        w.Relation(iri, v::kSomkbConnectsPlace, it->second);
        w.Relation(iri, side == 0 ? v::kSomkbPlaceLeftOfDoor : v::kSomkbPlaceRightOfDoor,
                   it->second);
        if (!kitchen_map.empty() && kitchen != nullptr && d.places[side] == kitchen->id) {
          w.Relation(iri, v::kSomkbConnectsPlace, kitchen_map);
        }
      }
      ++rec.doors;
    }
    if (!kitchen_map.empty() && kitchen != nullptr) {
      w.Relation(place_iri[kitchen->id], v::kSomkbDescribedBy, kitchen_map);
      rec.kitchen_map = kitchen_map;
      rec.kitchen_place = place_iri[kitchen->id];
    }
    for (const Place& p : mapper.places()) {
      const Eigen::Isometry3d T = Pose3(p.reference);
      std::vector<std::string> object_iri(p.objects.size());
      for (size_t k = 0; k < p.objects.size(); ++k) {
        const ObjectNode& o = p.objects[k];
        // The graph's door nodes are the Doors above (connectsPlace), not objects.
        if (o.type == "door") continue;
        const std::string iri =
            w.FreshIri(v::kKnowrob, Capitalised(o.type) + "_P" + std::to_string(p.id) + "_" +
                                        std::to_string(o.id));
        w.Individual(iri, ObjectClass(o.type), o.type);
        w.Value(iri, v::kSomkbObjectType, store::Term::Literal(o.type));
        w.Relation(iri, v::kSomkbInPlace, place_iri[p.id]);
        Eigen::Isometry3d T_obj = Eigen::Isometry3d::Identity();
        T_obj.linear() = T.linear();
        T_obj.translation() = T * o.position;
        if (auto r = w.Perception(iri, T_obj, time); !r.ok()) return r.status();
        if (Status s = w.Confidence(iri, std::clamp(o.existence, 0.0, 1.0)); !s.ok()) return s;
        w.Value(iri, v::kSomkbPositionCovariance,
                store::Term::Literal(
                    CovarianceText(T.linear() * o.covariance * T.linear().transpose())));
        w.Value(iri, v::kSomkbObservationCount, store::Term::Integer(o.observations));
        object_iri[k] = iri;
        ++rec.objects;
      }
      for (const Relation& r : p.relations) {
        if (object_iri[r.a].empty() || object_iri[r.b].empty()) continue;  // a door node
        const std::string iri = w.FreshIri(v::kSomkb, "Relation_P" + std::to_string(p.id) + "_" +
                                                          std::to_string(p.objects[r.a].id) + "_" +
                                                          std::to_string(p.objects[r.b].id));
        w.Individual(iri, v::kSomkbObjectRelation);
        w.Relation(iri, v::kSomkbRelationFrom, object_iri[r.a]);
        w.Relation(iri, v::kSomkbRelationTo, object_iri[r.b]);
        w.Value(iri, v::kSomkbRelationDistance, store::Term::Double(r.f.x()));
        w.Value(iri, v::kSomkbRelationAzimuth, store::Term::Double(r.f.y()));
        w.Value(iri, v::kSomkbRelationElevation, store::Term::Double(r.f.z()));
        w.Value(iri, v::kSomkbRelationCovariance,
                store::Term::Literal(CovarianceText(r.covariance)));
        if (Status s = w.Confidence(iri, std::clamp(r.existence, 0.0, 1.0)); !s.ok()) return s;
        ++rec.relations;
      }
    }
    int index = 0;
    for (const VisitRecord& vr : mapper.visits()) {
      ++index;
      auto it = place_iri.find(vr.place);
      if (it == place_iri.end()) continue;
      const std::string iri = w.FreshIri(
          v::kSomkb, std::string(v::LocalName(rec.map)) + "_visit_" + std::to_string(index));
      w.Individual(iri, v::kSomkbPlaceVisit);
      w.Relation(iri, v::kSomkbVisitedPlace, it->second);
      w.Value(iri, v::kSomkbVisitIndex, store::Term::Integer(index));
      w.Value(iri, v::kSomkbVisitStart, store::Term::Double(vr.t_begin));
      w.Value(iri, v::kSomkbVisitEnd, store::Term::Double(vr.t_end));
      w.Value(iri, v::kSomkbVisitOutcome, store::Term::Literal(vr.outcome));
      if (vr.door >= 0 && vr.door < static_cast<int>(mapper.doors().size())) {
        w.Relation(iri, v::kSomkbEnteredThrough, door_iri[mapper.doors()[vr.door].id]);
      }
      auto best = place_iri.find(vr.recognition.best.place);
      if (best != place_iri.end()) {
        w.Relation(iri, v::kSomkbBestMatch, best->second);
        w.Value(iri, v::kSomkbMatchScore, store::Term::Double(vr.recognition.best.score));
        w.Value(iri, v::kSomkbMatchMargin, store::Term::Double(vr.recognition.margin));
        w.Value(iri, v::kSomkbRecognised, store::Term::Boolean(vr.recognition.recognised));
      }
      ++rec.visits;
    }
    return Status::Ok();
  });
  if (!st.ok()) return st;
  return rec;
}

Status RegisterCogmapExtension() {
  for (const auto& name : reason::RegisteredExtensions()) {
    if (name == "cogmap") return Status::Ok();
  }
  reason::Extension e;
  e.name = "cogmap";
  e.rule_files = {{"cogmap.pl", kRules}};
  Status st = reason::RegisterExtension(std::move(e));
  // Another thread may have registered it between the check and here.
  if (st.code() == StatusCode::kAlreadyExists) return Status::Ok();
  return st;
}

}  // namespace somkb::cogmap
