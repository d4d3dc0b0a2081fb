// SPDX-License-Identifier: BSD-3-Clause
//
// The laser structure of places and its part in place classification: the
// features on hand-made scans, the structural likelihood and the naive-Bayes
// combination by hand, a long narrow place with many doors classified a
// corridor with no objects or ambiguous ones, and the objects-only mode left
// as it was.
#include "somkb/cogmap/place_structure.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "somkb/cogmap/concept_learning.h"
#include "somkb/cogmap/concepts.h"
#include "somkb/cogmap/mapper.h"
#include "somkb/cogmap/office_sim.h"

namespace somkb::cogmap {
namespace {

constexpr double kPi = std::numbers::pi;

// Adds `n` visits of `category` with the same bins.
void AddVisits(PlaceConcepts* c, const std::string& category, const StructureBins& bins, int n) {
  for (int k = 0; k < n; ++k) c->AddStructure(category, bins);
}

// Object concepts where the corridor's objects are the offices' too, and
// structure counts shaped like the training floors' (cogmap_figures
// --structure): corridors about 2 m wide, rooms wider.
PlaceConcepts AmbiguousObjectsAndStructure() {
  PlaceConcepts c;
  for (int k = 0; k < 6; ++k) c.AddPlace("office", {"door", "book", "mug", "table"});
  for (int k = 0; k < 3; ++k) c.AddPlace("kitchen", {"door", "mug", "tea", "table"});
  c.AddPlace("corridor", {"door", "book", "mug"});
  AddVisits(&c, "corridor", {1, 1, 2}, 20);
  AddVisits(&c, "corridor", {2, 1, 2}, 10);
  AddVisits(&c, "corridor", {0, 1, 1}, 10);
  AddVisits(&c, "office", {0, 2, 1}, 25);
  AddVisits(&c, "kitchen", {0, 0, 2}, 10);
  return c;
}

TEST(PlaceStructureTest, WidthIsTheNearestReturnOnEachSideMedianOverScans) {
  LaserScan s;
  s.angle_min = -kPi / 2;
  s.angle_increment = kPi / 4;  // beams at -90, -45, 0, 45, 90 degrees
  s.max_range = 40;
  s.ranges = {1.0f, 3.0f, 5.0f, 2.0f, 1.2f};
  PlaceStructure p;
  p.AddScan(s, {});
  // Right side [-90, 0]: min(1, 3, 5); left side [0, 90]: min(5, 2, 1.2).
  EXPECT_NEAR(p.Width(), 1.0 + 1.2, 1e-6);
  s.ranges = {2.0f, 2.0f, 2.0f, 2.0f, 2.0f};
  p.AddScan(s, {});
  s.ranges = {0.5f, 4.0f, 4.0f, 4.0f, 0.5f};
  p.AddScan(s, {});
  // Widths 2.2, 4 and 1: the median.
  EXPECT_NEAR(p.Width(), 2.2, 1e-6);
  // A side without returns is as open as the laser reaches.
  PlaceStructure open;
  s.ranges = {1.0f, 50.0f, 50.0f, 50.0f, 50.0f};
  open.AddScan(s, {});
  EXPECT_NEAR(open.Width(), 1.0 + 40.0, 1e-6);
}

TEST(PlaceStructureTest, ElongationOfTheWallPointsEachCellOnce) {
  PlaceStructure p;
  // Two walls 1 m apart, 4 m long, sampled at their ends: var x = 4, var y = 0.25.
  for (const Eigen::Vector2d& q : {Eigen::Vector2d(0.05, 0.05), Eigen::Vector2d(4.05, 0.05),
                                   Eigen::Vector2d(0.05, 1.05), Eigen::Vector2d(4.05, 1.05)}) {
    p.AddPoint(q);
  }
  EXPECT_NEAR(p.Elongation(), std::sqrt(4.0 / 0.25), 1e-9);
  // More returns in a cell already hit change nothing (near walls would
  // otherwise outweigh far ones).
  for (int k = 0; k < 50; ++k) p.AddPoint(Eigen::Vector2d(0.06, 0.07));
  EXPECT_EQ(p.points(), 4);
  EXPECT_NEAR(p.Elongation(), 4.0, 1e-9);
}

TEST(PlaceStructureTest, BinsAtTheirEdges) {
  EXPECT_EQ(StructureBinCount(kWidth), 3);
  EXPECT_EQ(StructureBin(kWidth, 1.89), 0);
  EXPECT_EQ(StructureBin(kWidth, 1.9), 1);  // bins are [edge_k, edge_k+1)
  EXPECT_EQ(StructureBin(kWidth, 2.31), 2);
  EXPECT_EQ(StructureBin(kDoors, 1), 0);
  EXPECT_EQ(StructureBin(kDoors, 2), 1);
  EXPECT_EQ(StructureBin(kDoors, 7), 2);
  EXPECT_EQ(StructureFeatureFromName("width"), kWidth);
  EXPECT_EQ(StructureFeatureFromName("area"), -1);
  EXPECT_EQ(StructureGroup("corridor"), "corridor");
  EXPECT_EQ(StructureGroup("printer_room"), "room");
}

TEST(StructureConceptsTest, LaplaceOverTheBinsOfTheCategorysGroupByHand) {
  PlaceConcepts c;
  c.AddStructure("corridor", {1, 1, 2});
  c.AddStructure("corridor", {2, 1, 2});
  c.AddStructure("office", {0, 2, 0});
  c.AddStructure("kitchen", {0, 2, 1});
  EXPECT_EQ(c.StructureVisits("corridor"), 2);
  EXPECT_EQ(c.StructureVisits("office"), 2);  // the room group: office and kitchen
  EXPECT_DOUBLE_EQ(c.StructureLikelihood(kWidth, 1, "corridor"), 3.0 / 5.0);  // (2+1)/(2+3)
  EXPECT_DOUBLE_EQ(c.StructureLikelihood(kElongation, 2, "corridor"), 2.0 / 5.0);
  EXPECT_DOUBLE_EQ(c.StructureLikelihood(kWidth, 0, "corridor"), 1.0 / 5.0);  // never seen
  EXPECT_DOUBLE_EQ(c.StructureLikelihood(kWidth, 2, "office"), 3.0 / 5.0);
  EXPECT_DOUBLE_EQ(c.StructureLikelihood(kDoors, 0, "kitchen"), 2.0 / 5.0);  // the office's
  EXPECT_DOUBLE_EQ(c.StructureLikelihood(kDoors, 0, "printer_room"), 2.0 / 5.0);
  PlaceConcepts none;
  EXPECT_FALSE(none.has_structure());
  EXPECT_DOUBLE_EQ(none.StructureLikelihood(kDoors, 1, "office"), 1.0 / 3.0);  // (0+1)/(0+3)
}

TEST(StructureConceptsTest, SerializeRoundTripsAndBadStructureLinesNameTheLine) {
  const PlaceConcepts c = AmbiguousObjectsAndStructure();
  Result<PlaceConcepts> back = PlaceConcepts::Parse(c.Serialize(), "c.txt");
  ASSERT_TRUE(back.ok()) << back.status();
  for (const char* category : {"corridor", "office", "kitchen"}) {
    for (int f = 0; f < kStructureFeatures; ++f) {
      for (int b = 0; b < StructureBinCount(f); ++b) {
        EXPECT_DOUBLE_EQ(back->StructureLikelihood(f, b, category),
                         c.StructureLikelihood(f, b, category));
      }
    }
  }
  Result<PlaceConcepts> feature =
      PlaceConcepts::Parse("VISITS room 3\nSTRUCTURE room area 1 2\n", "c.txt");
  ASSERT_FALSE(feature.ok());
  EXPECT_NE(feature.status().message().find("c.txt:2"), std::string::npos) << feature.status();
  EXPECT_NE(feature.status().message().find("area"), std::string::npos) << feature.status();
  Result<PlaceConcepts> group = PlaceConcepts::Parse("VISITS office 3\n", "c.txt");
  ASSERT_FALSE(group.ok());
  EXPECT_NE(group.status().message().find("c.txt:1"), std::string::npos) << group.status();
  Result<PlaceConcepts> over =
      PlaceConcepts::Parse("VISITS room 1\nSTRUCTURE room width 2 2\n", "c.txt");
  EXPECT_FALSE(over.ok());
}

TEST(StructureClassifierTest, NaiveBayesWithTheObjectsByHand) {
  PlaceConcepts c;
  c.AddPlace("office", {"shelf"});
  c.AddPlace("corridor", {"book"});
  c.AddStructure("corridor", {1, 1, 2});
  c.AddStructure("office", {0, 2, 0});
  ClassifierOptions uniform;
  uniform.prior_from_counts = false;
  PlaceClassifier cls(&c, uniform);
  cls.Observe("book", 1.0);
  // Objects: office (0+1)/(1+2) = 1/3, corridor (1+1)/(1+2) = 2/3.
  EXPECT_NEAR(cls.beliefs().at("corridor"), 2.0 / 3.0, 1e-12);
  cls.SetStructure({0, 2, 0});  // a room's structure
  // Each feature: the room's bin (1+1)/(1+3) = 1/2 for the office, (0+1)/(1+3)
  // = 1/4 for the corridor.
  const double office = 1.0 / 3.0 * std::pow(0.5, 3), corridor = 2.0 / 3.0 * std::pow(0.25, 3);
  EXPECT_NEAR(cls.beliefs().at("office"), office / (office + corridor), 1e-12);
  EXPECT_NEAR(cls.object_beliefs().at("office"), 1.0 / 3.0, 1e-12);
  EXPECT_EQ(cls.Decide().category, "office");
  EXPECT_EQ(cls.DecideObjectsOnly().category, "corridor");
  // The structure is one observation, refined, not one per call.
  cls.SetStructure({0, 2, 0});
  EXPECT_NEAR(cls.beliefs().at("office"), office / (office + corridor), 1e-12);
  // Objects after the structure: the structure stays folded in.
  cls.Observe("shelf", 1.0);
  const double o2 = 1.0 / 3.0 * 2.0 / 3.0, c2 = 2.0 / 3.0 * 1.0 / 3.0;  // objects
  const double office2 = o2 * std::pow(0.5, 3), corridor2 = c2 * std::pow(0.25, 3);
  EXPECT_NEAR(cls.beliefs().at("office"), office2 / (office2 + corridor2), 1e-12);
  cls.Reset();
  EXPECT_FALSE(cls.uses_structure());
  EXPECT_DOUBLE_EQ(cls.beliefs().at("office"), 0.5);
}

TEST(StructureClassifierTest, ObjectsOnlyModeIsTheClassifierWithoutStructure) {
  const PlaceConcepts with = AmbiguousObjectsAndStructure();
  PlaceConcepts without;
  for (int k = 0; k < 6; ++k) without.AddPlace("office", {"door", "book", "mug", "table"});
  for (int k = 0; k < 3; ++k) without.AddPlace("kitchen", {"door", "mug", "tea", "table"});
  without.AddPlace("corridor", {"door", "book", "mug"});
  ClassifierOptions objects_only;
  objects_only.use_structure = false;
  PlaceClassifier a(&with, objects_only), b(&without);
  for (const char* t : {"door", "book", "mug"}) {
    a.SetStructure({1, 1, 2});
    b.SetStructure({1, 1, 2});  // no structure statistics: ignored
    a.Observe(t, 0.9);
    b.Observe(t, 0.9);
    EXPECT_FALSE(a.uses_structure());
    EXPECT_FALSE(b.uses_structure());
    for (const auto& [category, belief] : b.beliefs()) {
      EXPECT_DOUBLE_EQ(a.beliefs().at(category), belief) << category;
      EXPECT_DOUBLE_EQ(a.object_beliefs().at(category), belief) << category;
    }
    EXPECT_EQ(a.Decide().category, b.Decide().category);
  }
}

// The robot driving the length of a simulated floor's corridor (doors on
// both sides), never entering a room: one visit of a long narrow place.
struct CorridorDrive {
  OfficeFloor floor;
  std::vector<LaserScan> scans;
};

CorridorDrive DriveTheCorridor() {
  CorridorDrive d{MakeOfficeFloor(5, 6), {}};
  const SimPlace& c = d.floor.places[0];
  double t = 0;
  for (double x = c.min.x() + 0.6; x < c.max.x() - 0.6; x += 0.15, t += 0.2) {
    LaserScan s;
    s.timestamp = t;
    s.pose = {x, 0, 0};
    s.angle_min = -kPi / 2;
    s.angle_increment = kPi / 180;
    s.max_range = 81.9;
    for (int i = 0; i < 181; ++i) {
      const double a = s.Bearing(i);
      const double r =
          CastRay(d.floor.walls, Eigen::Vector2d(x, 0), Eigen::Vector2d(std::cos(a), std::sin(a)));
      s.ranges.push_back(static_cast<float>(r < 30 ? r : 81.91));
    }
    d.scans.push_back(std::move(s));
  }
  return d;
}

TEST(StructureClassifierTest, ALongNarrowPlaceWithManyDoorsIsACorridor) {
  const PlaceConcepts concepts = AmbiguousObjectsAndStructure();
  const CorridorDrive drive = DriveTheCorridor();
  ASSERT_GE(drive.floor.doors.size(), 6u);
  for (const bool with_objects : {false, true}) {
    CogMapper mapper(MapperOptions{}, &concepts);
    for (size_t k = 0; k < drive.scans.size(); ++k) {
      mapper.AddScan(drive.scans[k]);
      if (with_objects && k == drive.scans.size() / 2) {
        // A book and a mug ahead: as much an office's as the corridor's.
        for (const char* type : {"book", "mug"}) {
          ObjectDetection det;
          det.timestamp = drive.scans[k].timestamp;
          det.type = type;
          det.p_camera = Eigen::Vector3d(type[0] == 'b' ? 0.3 : -0.3, 0.4, 2.0);
          det.covariance = Eigen::Matrix3d::Identity() * 1e-3;
          det.existence = 0.9;
          mapper.AddDetection(det);
        }
      }
    }
    mapper.Finish();
    ASSERT_EQ(mapper.visits().size(), 1u);
    const VisitRecord& v = mapper.visits()[0];
    EXPECT_NEAR(v.width, 2.0, 0.15) << "walls at y = +-1";
    EXPECT_GE(v.doors_sighted, 3) << "doors on both sides";
    EXPECT_EQ(v.structure[kWidth], 1);
    EXPECT_EQ(v.category, "corridor") << (with_objects ? "book and mug" : "no objects");
    ASSERT_EQ(mapper.places().size(), 1u);
    EXPECT_EQ(mapper.places()[0].category, "corridor");
    EXPECT_GT(mapper.places()[0].category_beliefs.at("corridor"), 0.9);
    if (with_objects) {
      // The objects alone lead with the office (more offices mapped).
      EXPECT_EQ(v.leading_objects, "office");
    }
  }
}

TEST(ConceptLearningTest, StructureCountedWhileMappingALabelledFloor) {
  std::vector<StructureSample> samples;
  const PlaceConcepts c = LearnConceptsWhileMapping(2000, 2, 1, MapperOptions{}, &samples);
  const PlaceConcepts objects = LearnConcepts(2000, 2);
  EXPECT_EQ(c.Serialize().substr(0, objects.Serialize().size()), objects.Serialize());
  ASSERT_GE(samples.size(), 10u);  // the corridor between every two rooms, each room twice
  int corridors = 0, rooms = 0;
  for (const StructureSample& s : samples) (s.category == "corridor" ? corridors : rooms) += 1;
  EXPECT_EQ(c.StructureVisits("corridor"), corridors);
  EXPECT_EQ(c.StructureVisits("office"), rooms);
  // Every corridor visit about 2 m wide; no room visit is.
  EXPECT_EQ(c.StructureCount(kWidth, 1, "corridor"), corridors);
  EXPECT_EQ(c.StructureCount(kWidth, 1, "kitchen"), 0);
}

}  // namespace
}  // namespace somkb::cogmap
