// SPDX-License-Identifier: BSD-3-Clause
//
// The cognitive map in the KB: a simulated floor mapped, recorded through the
// som writer, and asked through the query path (KnowledgeBase::AskAll, what
// `somkb query` and the server's ask op call) with the cogmap predicates; the
// SOM+ kitchen map (data/kitchen.ttl) as a place of it.
#include "somkb/cogmap/cogmap_kb.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>

#include "somkb/cogmap/office_sim.h"
#include "somkb/config.h"
#include "somkb/som/vocabulary.h"

namespace somkb::cogmap {
namespace {

namespace v = som::vocab;

// The nodes of a place that are recorded as objects (door nodes are Doors).
size_t Objects(const Place& p) {
  return std::count_if(p.objects.begin(), p.objects.end(),
                       [](const ObjectNode& o) { return o.type != "door"; });
}

void Drive(const SimRun& run, CogMapper* mapper) {
  size_t k = 0;
  for (const LaserScan& s : run.scans) {
    mapper->AddScan(s);
    while (k < run.detections.size() && run.detections[k].timestamp <= s.timestamp + 1e-9) {
      mapper->AddDetection(run.detections[k++]);
    }
  }
  mapper->Finish();
}

std::string Q(const std::string& iri) { return "'" + iri + "'"; }

const reason::Value& Bound(const reason::Solution& s, const std::string& name) {
  for (const reason::Binding& b : s.bindings) {
    if (b.name == name) return b.value;
  }
  static const reason::Value none;
  ADD_FAILURE() << name << " unbound in " << s.ToText();
  return none;
}

double Number(const reason::Value& v) {
  return v.kind == reason::Value::Kind::kInteger ? static_cast<double>(v.integer) : v.real;
}

class CogmapKbTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    ASSERT_TRUE(RegisterCogmapExtension().ok());
    const OfficeFloor floor = MakeOfficeFloor(4, 4);
    SimOptions o;
    o.seed = 4;
    run_ = new SimRun(SimulateRun(floor, o));
    concepts_ = new PlaceConcepts(LearnConcepts(2000, 10));
    mapper_ = new CogMapper(MapperOptions{}, concepts_);
    Drive(*run_, mapper_);
  }
  static void TearDownTestSuite() {
    delete mapper_;
    delete concepts_;
    delete run_;
  }
  void SetUp() override {
    auto kb = reason::KnowledgeBase::OpenMemory();
    ASSERT_TRUE(kb.ok()) << kb.status();
    kb_ = std::move(*kb);
  }
  std::vector<reason::Solution> Ask(const std::string& goal) const {
    auto r = kb_->AskAll(goal);
    EXPECT_TRUE(r.ok()) << goal << ": " << r.status();
    return r.ok() ? *r : std::vector<reason::Solution>{};
  }
  static std::string PlaceIri(int id) { return v::Knowrob("Place_P" + std::to_string(id)); }

  static SimRun* run_;
  static PlaceConcepts* concepts_;
  static CogMapper* mapper_;
  std::unique_ptr<reason::KnowledgeBase> kb_;
};

SimRun* CogmapKbTest::run_ = nullptr;
PlaceConcepts* CogmapKbTest::concepts_ = nullptr;
CogMapper* CogmapKbTest::mapper_ = nullptr;

TEST_F(CogmapKbTest, RecordsEveryPlaceDoorObjectAndVisit) {
  auto rec = RecordCogMap(*kb_, *mapper_, "floor4.carmen");
  ASSERT_TRUE(rec.ok()) << rec.status();
  size_t objects = 0;
  for (const Place& p : mapper_->places()) objects += Objects(p);
  EXPECT_EQ(rec->places, static_cast<int>(mapper_->places().size()));
  EXPECT_EQ(rec->doors, static_cast<int>(mapper_->doors().size()));
  EXPECT_EQ(rec->objects, static_cast<int>(objects));
  EXPECT_EQ(rec->visits, static_cast<int>(mapper_->visits().size()));
  ASSERT_GE(rec->places, 5);  // the corridor and four rooms
  // KnowRob's classes: the corridor a Corridor (a Hallway), the rooms rooms.
  int corridors = 0, rooms = 0;
  for (const Place& p : mapper_->places()) {
    corridors += p.category == "corridor";
    rooms += !p.category.empty() && p.category != "corridor";
  }
  // Whatever the classifier decided (its short corridor visits often stay
  // undecided): every decided place is typed by its category's class.
  ASSERT_GE(corridors + rooms, 4);
  EXPECT_EQ(Ask("rdfs_individual_of(P, knowrob:'Hallway')").size(), static_cast<size_t>(corridors));
  EXPECT_EQ(Ask("rdfs_individual_of(P, knowrob:'RoomInAConstruction')").size(),
            static_cast<size_t>(rooms));
  EXPECT_EQ(Ask("rdfs_individual_of(D, knowrob:'Door')").size(), mapper_->doors().size());
}

TEST_F(CogmapKbTest, PlaceCategoryGivesTheHypothesesBestFirst) {
  ASSERT_TRUE(RecordCogMap(*kb_, *mapper_, "floor4").ok());
  for (const Place& p : mapper_->places()) {
    const auto sols = Ask("place_category(" + Q(PlaceIri(p.id)) + ", C, B)");
    ASSERT_EQ(sols.size(), p.category_beliefs.size()) << "P" << p.id;
    double sum = 0, previous = 2;
    for (const reason::Solution& s : sols) {
      const std::string c = Bound(s, "C").text;
      const double b = Number(Bound(s, "B"));
      ASSERT_TRUE(p.category_beliefs.count(c)) << c;
      EXPECT_NEAR(b, p.category_beliefs.at(c), 1e-9) << c;
      EXPECT_LE(b, previous);
      previous = b;
      sum += b;
    }
    EXPECT_NEAR(sum, 1.0, 1e-6) << "P" << p.id;
    if (!p.category.empty()) {
      EXPECT_EQ(Bound(sols.front(), "C").text, p.category);
    }
  }
  // Unbound place: every place's hypotheses.
  size_t all = 0;
  for (const Place& p : mapper_->places()) all += p.category_beliefs.size();
  EXPECT_EQ(Ask("place_category(P, C, B)").size(), all);
}

// place_category/3 reads the classifier's posterior: with the laser
// structure in the concepts it is the objects-and-structure one, which makes
// the corridor a corridor where its objects alone do not.
TEST_F(CogmapKbTest, PlaceCategoryAgreesWithTheObjectsAndStructureClassifier) {
  PlaceConcepts concepts = *concepts_;
  // Shaped like the training floors' counts (cogmap_figures --structure):
  // corridors about 2 m wide (width bin 1), rooms narrower or wider.
  for (int k = 0; k < 40; ++k) concepts.AddStructure("corridor", {k % 3, 1, k % 3});
  for (int k = 0; k < 40; ++k) {
    concepts.AddStructure("office", {k % 4 == 0 ? 1 : 0, k % 4 == 0 ? 0 : 2, 1 + k % 2});
  }
  CogMapper mapper(MapperOptions{}, &concepts);
  Drive(*run_, &mapper);
  ASSERT_TRUE(RecordCogMap(*kb_, mapper, "floor4s").ok());
  int corridors = 0;
  for (const Place& p : mapper.places()) {
    const auto sols = Ask("place_category(" + Q(PlaceIri(p.id)) + ", C, B)");
    ASSERT_EQ(sols.size(), p.category_beliefs.size()) << "P" << p.id;
    for (const reason::Solution& s : sols) {
      EXPECT_NEAR(Number(Bound(s, "B")), p.category_beliefs.at(Bound(s, "C").text), 1e-9);
    }
    if (p.category == "corridor") {
      ++corridors;
      EXPECT_EQ(Bound(sols.front(), "C").text, "corridor");
      EXPECT_GT(Number(Bound(sols.front(), "B")), 0.5);
    }
  }
  EXPECT_EQ(corridors, 1);
  // The place the corridor's visits went to: every one of them classified a
  // corridor with the structure, as the KB says.
  for (const VisitRecord& v : mapper.visits()) {
    const Place* p = nullptr;
    for (const Place& q : mapper.places()) {
      if (q.id == v.place) p = &q;
    }
    ASSERT_NE(p, nullptr);
    if (p->category == "corridor") {
      EXPECT_EQ(v.leading, "corridor");
    }
  }
}

TEST_F(CogmapKbTest, DoorsObjectsAndPlacesOfObjects) {
  ASSERT_TRUE(RecordCogMap(*kb_, *mapper_, "floor4").ok());
  int linked = 0;
  for (const Door& d : mapper_->doors()) {
    if (d.places[0] < 0 || d.places[1] < 0) continue;
    ++linked;
    const auto sols = Ask("doors_between(" + Q(PlaceIri(d.places[0])) + ", " +
                          Q(PlaceIri(d.places[1])) + ", Ds)");
    ASSERT_EQ(sols.size(), 1u) << "D" << d.id;
    const reason::Value& ds = Bound(sols[0], "Ds");
    ASSERT_EQ(ds.kind, reason::Value::Kind::kList);
    const std::string iri = v::Knowrob("Door_D" + std::to_string(d.id));
    EXPECT_TRUE(std::any_of(ds.args.begin(), ds.args.end(), [&](const reason::Value& x) {
      return x.text == iri;
    })) << sols[0].ToText();
  }
  EXPECT_GE(linked, 4);
  // Enumerated both ways round: each linked pair twice.
  std::set<std::pair<int, int>> pairs;
  for (const Door& d : mapper_->doors()) {
    if (d.places[0] >= 0 && d.places[1] >= 0 && d.places[0] != d.places[1]) {
      pairs.insert({d.places[0], d.places[1]});
      pairs.insert({d.places[1], d.places[0]});
    }
  }
  EXPECT_EQ(Ask("doors_between(A, B, Ds)").size(), pairs.size());
  // Two rooms are joined only through the corridor: no door between them.
  for (const Place& a : mapper_->places()) {
    for (const Place& b : mapper_->places()) {
      if (a.id == b.id || pairs.count({a.id, b.id})) continue;
      EXPECT_TRUE(
          Ask("doors_between(" + Q(PlaceIri(a.id)) + ", " + Q(PlaceIri(b.id)) + ", _)").empty());
    }
  }

  for (const Place& p : mapper_->places()) {
    const auto sols = Ask("objects_in_place(" + Q(PlaceIri(p.id)) + ", Os)");
    ASSERT_EQ(sols.size(), 1u);
    EXPECT_EQ(Bound(sols[0], "Os").args.size(), Objects(p)) << "P" << p.id;
    for (const reason::Value& o : Bound(sols[0], "Os").args) {
      const auto of = Ask("place_of(" + Q(o.text) + ", P)");
      ASSERT_EQ(of.size(), 1u) << o.text;
      EXPECT_EQ(Bound(of[0], "P").text, PlaceIri(p.id));
    }
  }
  // An object's pose is a perception in the map frame: its place's frame
  // applied to its position; its existence belief is somkb:confidence.
  const Place& p = mapper_->places().back();
  ASSERT_GT(Objects(p), 0u);
  const ObjectNode& o = *std::find_if(p.objects.begin(), p.objects.end(),
                                      [](const ObjectNode& n) { return n.type != "door"; });
  std::string type = o.type;
  type[0] = static_cast<char>(std::toupper(type[0]));
  const std::string iri =
      v::Knowrob(type + "_P" + std::to_string(p.id) + "_" + std::to_string(o.id));
  const auto pose = Ask("current_object_pose(" + Q(iri) + ", Pose)");
  ASSERT_EQ(pose.size(), 1u) << iri;
  const auto& m = Bound(pose[0], "Pose").args;
  ASSERT_EQ(m.size(), 16u);
  const Eigen::Vector2d w = p.reference.Apply(o.position.head<2>());
  EXPECT_NEAR(Number(m[3]), w.x(), 1e-6);
  EXPECT_NEAR(Number(m[7]), w.y(), 1e-6);
  EXPECT_NEAR(Number(m[11]), o.position.z(), 1e-6);
  const auto conf = Ask("rdf_has(" + Q(iri) + ", somkb:confidence, literal(type(_, E)))");
  ASSERT_EQ(conf.size(), 1u);
  EXPECT_NEAR(std::stod(Bound(conf[0], "E").text), o.existence, 1e-9);
}

TEST_F(CogmapKbTest, RecognisedPlaceGivesTheRecognisedVisits) {
  ASSERT_TRUE(RecordCogMap(*kb_, *mapper_, "floor4").ok());
  std::multiset<std::pair<int, long>> expected;  // (known place, score x 1e6)
  for (const VisitRecord& vr : mapper_->visits()) {
    if (vr.recognition.recognised) {
      expected.insert({vr.recognition.best.place, std::lround(vr.recognition.best.score * 1e6)});
    }
  }
  // The second pass revisits rooms with two objects moved: some are recognised.
  ASSERT_FALSE(expected.empty());
  std::multiset<std::pair<int, long>> got;
  for (const reason::Solution& s : Ask("recognised_place(V, K, S)")) {
    const std::string k = Bound(s, "K").text;
    int id = -1;
    for (const Place& p : mapper_->places()) id = PlaceIri(p.id) == k ? p.id : id;
    got.insert({id, std::lround(Number(Bound(s, "S")) * 1e6)});
  }
  EXPECT_EQ(got, expected);
}

TEST_F(CogmapKbTest, TheSomKitchenMapIsAKitchenPlaceWithItsObjects) {
  ASSERT_TRUE(kb_->Load(std::filesystem::path(SOMKB_SOURCE_DIR) / "data" / "kitchen.ttl").ok());
  ASSERT_TRUE(RecordCogMap(*kb_, *mapper_, "floor4").ok());
  const std::string map = Q(v::Knowrob("DemoKitchenMap"));
  const auto cat = Ask("place_category(" + map + ", C, P)");
  ASSERT_EQ(cat.size(), 1u);
  EXPECT_EQ(Bound(cat[0], "C").text, "kitchen");
  EXPECT_DOUBLE_EQ(Number(Bound(cat[0], "P")), 1.0);
  const auto in_map = Ask("rdf_has(O, knowrob:describedInMap, " + map + ")");
  ASSERT_GT(in_map.size(), 10u);
  const auto objs = Ask("objects_in_place(" + map + ", Os)");
  ASSERT_EQ(objs.size(), 1u);
  EXPECT_EQ(Bound(objs[0], "Os").args.size(), in_map.size());
  const auto cup = Ask("place_of(knowrob:'Cup67', P)");
  ASSERT_EQ(cup.size(), 1u);
  EXPECT_EQ(Bound(cup[0], "P").text, v::Knowrob("DemoKitchenMap"));
  // One more place than the floor's: every place answers objects_in_place.
  EXPECT_EQ(Ask("objects_in_place(P, _)").size(), mapper_->places().size() + 1);
}

TEST_F(CogmapKbTest, RelationsBetweenObjectsCarryDistanceAngleCovarianceAndExistence) {
  auto rec = RecordCogMap(*kb_, *mapper_, "floor4");
  ASSERT_TRUE(rec.ok()) << rec.status();
  size_t pairs = 0;
  for (const Place& p : mapper_->places()) pairs += Objects(p) * (Objects(p) - 1) / 2;
  ASSERT_GT(pairs, 10u);
  EXPECT_EQ(rec->relations, static_cast<int>(pairs));
  EXPECT_EQ(Ask("rdfs_individual_of(R, somkb:'ObjectRelation')").size(), pairs);
  // One relation read back: the two objects, f and Bel2 as the graph has them.
  const Place& p = mapper_->places().back();
  const Relation* r = nullptr;
  for (const Relation& x : p.relations) {
    if (p.objects[x.a].type != "door" && p.objects[x.b].type != "door") r = &x;
  }
  ASSERT_NE(r, nullptr);
  const std::string iri =
      v::Somkb("Relation_P" + std::to_string(p.id) + "_" + std::to_string(p.objects[r->a].id) +
               "_" + std::to_string(p.objects[r->b].id));
  const auto sols = Ask("rdf_has(" + Q(iri) + ", somkb:relationFrom, A), rdf_has(" + Q(iri) +
                        ", somkb:relationTo, B), rdf_has(" + Q(iri) +
                        ", somkb:relationDistance, literal(type(_, D))), rdf_has(" + Q(iri) +
                        ", somkb:relationAzimuth, literal(type(_, Az))), rdf_has(" + Q(iri) +
                        ", somkb:relationCovariance, literal(C)), rdf_has(" + Q(iri) +
                        ", somkb:confidence, literal(type(_, E)))");
  ASSERT_EQ(sols.size(), 1u) << iri;
  EXPECT_EQ(Ask("place_of(" + Q(Bound(sols[0], "A").text) + ", P)").size(), 1u);
  EXPECT_NE(Bound(sols[0], "A").text, Bound(sols[0], "B").text);
  EXPECT_NEAR(std::stod(Bound(sols[0], "D").text), r->f.x(), 1e-9);
  EXPECT_NEAR(std::stod(Bound(sols[0], "Az").text), r->f.y(), 1e-9);
  EXPECT_NEAR(std::stod(Bound(sols[0], "E").text), r->existence, 1e-9);
  // The covariance text: six numbers, the first the distance variance.
  const std::string c = Bound(sols[0], "C").text;
  EXPECT_NEAR(std::stod(c.substr(0, c.find(' '))), r->covariance(0, 0),
              1e-9 + 1e-6 * r->covariance(0, 0));
}

TEST_F(CogmapKbTest, TheSomKitchenIsJoinedToTheFloorThroughTheKitchenPlacesDoor) {
  const Place* kitchen = nullptr;
  for (const Place& p : mapper_->places()) {
    if (p.category == "kitchen" && !p.doors.empty() &&
        (kitchen == nullptr || p.category_belief > kitchen->category_belief)) {
      kitchen = &p;
    }
  }
  ASSERT_NE(kitchen, nullptr) << "floor 4 has a kitchen room";
  // Without a SOM+ map nothing is joined.
  auto none = RecordCogMap(*kb_, *mapper_, "floor4a");
  ASSERT_TRUE(none.ok()) << none.status();
  EXPECT_TRUE(none->kitchen_map.empty());
  ASSERT_TRUE(kb_->Load(std::filesystem::path(SOMKB_SOURCE_DIR) / "data" / "kitchen.ttl").ok());
  auto rec = RecordCogMap(*kb_, *mapper_, "floor4b");
  ASSERT_TRUE(rec.ok()) << rec.status();
  const std::string map = v::Knowrob("DemoKitchenMap");
  EXPECT_EQ(rec->kitchen_map, map);
  ASSERT_FALSE(rec->kitchen_place.empty());
  // The kitchen's door, from the place on its other side (the corridor).
  const Door* door = nullptr;
  for (const Door& d : mapper_->doors()) {
    if (d.id == kitchen->doors.front()) door = &d;
  }
  ASSERT_NE(door, nullptr);
  const int other = door->places[0] == kitchen->id ? door->places[1] : door->places[0];
  ASSERT_GE(other, 0);
  // From the SOM+ map through the kitchen's door to the corridor, and back.
  const auto from_map = Ask("doors_between(" + Q(map) + ", P, Ds)");
  ASSERT_EQ(from_map.size(), 1u);
  const auto& ds = Bound(from_map[0], "Ds").args;
  ASSERT_EQ(ds.size(), kitchen->doors.size());
  const auto back = Ask("doors_between(P, " + Q(map) + ", " + "_)");
  EXPECT_EQ(back.size(), 1u);
  // The same written with KnowRob's prefix, as `somkb query` users do.
  const auto prefixed = Ask("doors_between(knowrob:'DemoKitchenMap', P, Ds)");
  ASSERT_EQ(prefixed.size(), 1u);
  EXPECT_EQ(Bound(prefixed[0], "P").text, Bound(from_map[0], "P").text);
  EXPECT_EQ(Ask("doors_between(P, knowrob:'DemoKitchenMap', _)").size(), 1u);
  const auto kitchen_doors = Ask("rdf_has(D, somkb:connectsPlace, " + Q(rec->kitchen_place) +
                                 "), rdf_has(D, somkb:connectsPlace, " + Q(map) + ")");
  EXPECT_EQ(kitchen_doors.size(), kitchen->doors.size());
  // The kitchen place and its SOM+ map are one room: no door between them.
  EXPECT_TRUE(Ask("doors_between(" + Q(rec->kitchen_place) + ", " + Q(map) + ", _)").empty());
  EXPECT_EQ(Ask("rdf_has(" + Q(rec->kitchen_place) + ", somkb:describedBy, " + Q(map) + ")").size(),
            1u);
  // A map named explicitly is joined even among several.
  RecordOptions named;
  named.kitchen_map = v::Knowrob("AnotherKitchenMap");
  auto rec2 = RecordCogMap(*kb_, *mapper_, "floor4c", named);
  ASSERT_TRUE(rec2.ok()) << rec2.status();
  EXPECT_EQ(rec2->kitchen_map, named.kitchen_map);
}

TEST(CogmapKbNames, ObjectAndPlaceClasses) {
  EXPECT_EQ(ObjectClass("mug"), v::Knowrob("DrinkingMug"));
  EXPECT_EQ(ObjectClass("copier"), v::Somkb("Copier"));
  EXPECT_EQ(ObjectClass("printer_cartridge"), v::Somkb("PrinterCartridge"));
  EXPECT_EQ(PlaceClass("office"), v::Knowrob("Office"));
  EXPECT_EQ(PlaceClass("printer_room"), v::Knowrob("RoomInAConstruction"));
  EXPECT_EQ(PlaceClass(""), v::Knowrob("Place"));
}

}  // namespace
}  // namespace somkb::cogmap
