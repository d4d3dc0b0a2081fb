// SPDX-License-Identifier: BSD-3-Clause
//
// The T-box (ontology/knowrob_somkb.ttl) loads through the store, defines what a
// semantic object map needs, and agrees with KnowRob's knowrob.owl on every term
// both define: rdfs:subClassOf parents (among shared classes), rdfs:domain,
// rdfs:range, rdfs:subPropertyOf and transitivity.
#include <gtest/gtest.h>

#include <set>
#include <string>

#include "ontology/rdf_graph.h"

namespace somkb::ontology_test {
namespace {

constexpr const char* kMine = "http://somkb.org/graph/T";
constexpr const char* kTheirs = "urn:test:knowrob.owl";

std::set<std::string> TypedAs(const RdfGraphs& g,
                              const std::string& type,
                              const std::string& graph) {
  return g.Subjects(kRdfType, type, graph);
}

std::set<std::string> Properties(const RdfGraphs& g, const std::string& graph) {
  std::set<std::string> out;
  for (const char* t : {"ObjectProperty", "DatatypeProperty"}) {
    for (const auto& p : TypedAs(g, std::string(kOwl) + t, graph)) out.insert(p);
  }
  return out;
}

class TboxTest : public ::testing::Test {
 protected:
  void SetUp() override { report_ = graphs_.Load(SourcePath("ontology/knowrob_somkb.ttl"), kMine); }
  RdfGraphs graphs_;
  store::LoadReport report_;
};

TEST_F(TboxTest, LoadsWithoutSkippingAnything) {
  EXPECT_GT(report_.triples_read, 900u);
  EXPECT_EQ(report_.triples_added, report_.triples_read);
  EXPECT_TRUE(report_.skipped.empty()) << report_.skipped.front().reason;
}

TEST_F(TboxTest, DefinesEveryTermASemanticMapNeeds) {
  const auto classes = TypedAs(graphs_, kOwlClass, kMine);
  for (const char* c : {"FurniturePiece",
                        "Cupboard",
                        "Drawer",
                        "Door",
                        "Handle",
                        "Hinge",
                        "Joint-Physical",
                        "HingedJoint",
                        "PrismaticJoint",
                        "FixedJoint",
                        "CounterTop",
                        "Table-PieceOfFurniture",
                        "WallOfAConstruction",
                        "FloorInAConstruction",
                        "CeilingInAConstruction",
                        "Refrigerator",
                        "Oven",
                        "Dishwasher",
                        "MicrowaveOven",
                        "Sink",
                        "Container",
                        "Cup",
                        "DinnerPlate",
                        "Bottle",
                        "DrinkingBottle",
                        "Kitchen",
                        "Office",
                        "Corridor",
                        "RoomInAConstruction",
                        "SemanticMapPerception",
                        "RotationMatrix3D",
                        "TimePoint",
                        "SemanticEnvironmentMap",
                        "Trajectory",
                        "PointOnTrajectory",
                        "Vector"}) {
    EXPECT_TRUE(classes.count(Kr(c))) << "class " << c << " is not defined";
  }
  const auto props = Properties(graphs_, kMine);
  for (const char* p : {"properPhysicalParts",
                        "hingedTo",
                        "prismaticallyConnectedTo",
                        "openingTrajectory",
                        "pointOnTrajectory",
                        "widthOfObject",
                        "depthOfObject",
                        "heightOfObject",
                        "eventOccursAt",
                        "objectActedOn",
                        "startTime",
                        "latestDetectionOfObject",
                        "previousDetectionOfObject",
                        "describedInMap",
                        "minJointValue",
                        "maxJointValue",
                        "connectedTo-Rigidly",
                        "direction",
                        "in-ContGeneric",
                        "on-Physical",
                        "m00",
                        "m03",
                        "m33"}) {
    EXPECT_TRUE(props.count(Kr(p))) << "property " << p << " is not defined";
  }
  EXPECT_TRUE(
      graphs_.Has(Kr("properPhysicalParts"), kRdfType, std::string(kOwl) + "TransitiveProperty"));
}

TEST_F(TboxTest, EveryTermHasALabelAndAComment) {
  std::set<std::string> terms = TypedAs(graphs_, kOwlClass, kMine);
  for (const auto& p : Properties(graphs_, kMine)) terms.insert(p);
  ASSERT_GT(terms.size(), 150u);
  for (const auto& t : terms) {
    EXPECT_EQ(graphs_.Objects(t, kLabel, kMine).size(), 1u) << t;
    EXPECT_EQ(graphs_.Objects(t, kComment, kMine).size(), 1u) << t;
  }
}

TEST_F(TboxTest, ParentsAndRangesAreDefinedTerms) {
  // A typo in a parent or range would make a class silently a root.
  const auto classes = TypedAs(graphs_, kOwlClass, kMine);
  for (const auto& c : classes) {
    for (const auto& p : graphs_.ObjectIris(c, kSubClassOf, kMine)) {
      EXPECT_TRUE(classes.count(p)) << c << " has undefined parent " << p;
    }
  }
  for (const auto& p : Properties(graphs_, kMine)) {
    for (const char* rel : {kDomain, kRange}) {
      for (const auto& c : graphs_.ObjectIris(p, rel, kMine)) {
        const bool builtin = c.rfind(kXsd, 0) == 0 || c == std::string(kOwl) + "Thing";
        EXPECT_TRUE(builtin || classes.count(c)) << p << " refers to undefined class " << c;
      }
    }
  }
}

TEST_F(TboxTest, KitchenHierarchyAsKnowrobHasIt) {
  const auto drawer = graphs_.Ancestors(Kr("Drawer"), kMine);
  EXPECT_TRUE(drawer.count(Kr("Container")));
  EXPECT_TRUE(drawer.count(Kr("StorageConstruct")));
  EXPECT_TRUE(graphs_.Ancestors(Kr("Cupboard"), kMine).count(Kr("Container")));
  EXPECT_TRUE(graphs_.Ancestors(Kr("Refrigerator"), kMine).count(Kr("HouseholdAppliance")));
  EXPECT_TRUE(graphs_.Ancestors(Kr("Handle"), kMine).count(Kr("PhysicalPartOfObject")));
  EXPECT_TRUE(graphs_.Ancestors(Kr("Kitchen"), kMine).count(Kr("Place")));
  EXPECT_TRUE(graphs_.Ancestors(Kr("SemanticMapPerception"), kMine).count(Kr("MentalEvent")));
  EXPECT_FALSE(graphs_.Ancestors(Kr("Cup"), kMine).count(Kr("FurniturePiece")));
}

class KnowrobAgreementTest : public TboxTest {
 protected:
  void SetUp() override {
    TboxTest::SetUp();
    const auto owl = SharedKnowrob("knowrob.owl");
    if (!std::filesystem::exists(owl)) GTEST_SKIP() << owl << " is absent (../shared not mounted)";
    graphs_.Load(owl, kTheirs);
  }
};

TEST_F(KnowrobAgreementTest, SharedClassesHaveTheSameParents) {
  const auto mine = TypedAs(graphs_, kOwlClass, kMine);
  const auto theirs = TypedAs(graphs_, kOwlClass, kTheirs);
  int shared = 0;
  for (const auto& c : mine) {
    if (!theirs.count(c)) continue;
    ++shared;
    const auto their_ancestors = graphs_.Ancestors(c, kTheirs);
    const auto my_ancestors = graphs_.Ancestors(c, kMine);
    // Every parent I state that knowrob.owl knows is an ancestor there ...
    for (const auto& p : graphs_.ObjectIris(c, kSubClassOf, kMine)) {
      if (theirs.count(p)) {
        EXPECT_TRUE(their_ancestors.count(p))
            << c << " subClassOf " << p << " is not in knowrob.owl";
      }
    }
    // ... and every parent knowrob.owl states that I define is an ancestor here.
    for (const auto& p : graphs_.ObjectIris(c, kSubClassOf, kTheirs)) {
      if (mine.count(p)) {
        EXPECT_TRUE(my_ancestors.count(p)) << c << " lacks knowrob.owl's parent " << p;
      }
    }
  }
  EXPECT_GE(shared, 100) << "too few shared classes: the test would prove little";
}

TEST_F(KnowrobAgreementTest, SharedPropertiesHaveTheSameDomainRangeAndParents) {
  const auto mine = Properties(graphs_, kMine);
  const auto theirs = Properties(graphs_, kTheirs);
  int shared = 0;
  const std::string transitive = std::string(kOwl) + "TransitiveProperty";
  for (const auto& p : mine) {
    if (!theirs.count(p)) continue;
    ++shared;
    EXPECT_EQ(graphs_.ObjectIris(p, kDomain, kMine), graphs_.ObjectIris(p, kDomain, kTheirs))
        << "domain of " << p;
    EXPECT_EQ(graphs_.ObjectIris(p, kRange, kMine), graphs_.ObjectIris(p, kRange, kTheirs))
        << "range of " << p;
    EXPECT_EQ(graphs_.ObjectIris(p, kSubPropertyOf, kMine),
              graphs_.ObjectIris(p, kSubPropertyOf, kTheirs))
        << "subPropertyOf of " << p;
    EXPECT_EQ(graphs_.Has(p, kRdfType, transitive, kMine),
              graphs_.Has(p, kRdfType, transitive, kTheirs))
        << "transitivity of " << p;
  }
  EXPECT_GE(shared, 60);
}

TEST_F(KnowrobAgreementTest, KitchenMapClassesAreAllDefined) {
  const auto map = SharedKnowrob("ias_semantic_map.owl");
  if (!std::filesystem::exists(map)) GTEST_SKIP() << map << " is absent";
  graphs_.Load(map, "urn:test:ias");
  // Every class an individual of the TUM kitchen map is typed with is in the T-box.
  const auto mine = TypedAs(graphs_, kOwlClass, kMine);
  std::set<std::string> used;
  graphs_.snapshot().Scan({.p = *graphs_.snapshot().LookupIri(kRdfType),
                           .g = *graphs_.snapshot().LookupIri("urn:test:ias")},
                          [&](const store::Quad& q) {
                            const auto o = graphs_.snapshot().Get(q.o);
                            if (o.value.rfind(kKr, 0) == 0) used.insert(std::string(o.value));
                            return true;
                          });
  EXPECT_GE(used.size(), 10u);
  for (const auto& c : used) EXPECT_TRUE(mine.count(c)) << "ias_semantic_map.owl uses " << c;
}

TEST_F(KnowrobAgreementTest, EveryComputableTargetIsDeclared) {
  const auto comp = SharedKnowrob("comp_spatial.owl");
  if (!std::filesystem::exists(comp)) GTEST_SKIP() << comp << " is absent";
  graphs_.Load(comp, "urn:test:comp_spatial");
  const auto props = Properties(graphs_, kMine);
  int targets = 0;
  graphs_.snapshot().Scan(
      {.p = *graphs_.snapshot().LookupIri("http://knowrob.org/kb/computable.owl#target")},
      [&](const store::Quad& q) {
        ++targets;
        const std::string t(graphs_.snapshot().Get(q.o).value);
        EXPECT_TRUE(props.count(t)) << "comp_spatial.owl computes undeclared " << t;
        return true;
      });
  EXPECT_GE(targets, 9);
}

}  // namespace
}  // namespace somkb::ontology_test
