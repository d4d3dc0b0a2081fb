// SPDX-License-Identifier: BSD-3-Clause
//
// The KnowledgeBase with the store and engine: KnowRob's own spatial fixture
// (test_comp_spatial.owl) in every mode, knowrob.owl + ias_semantic_map.owl,
// past-time queries over a moving object, units, rule persistence.
#include "somkb/reason/knowledge_base.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <set>

namespace somkb::reason {
namespace {

namespace fs = std::filesystem;
const std::string kKo = "http://knowrob.org/kb/knowrob.owl#";
const std::string kSp = "http://knowrob.org/kb/test_comp_spatial.owl#";

fs::path Shared(const std::string& name) {
  return fs::path(SOMKB_SHARED_DIR) / "data" / "knowrob" / name;
}

std::unique_ptr<KnowledgeBase> NewKb(const KbOptions& options = {}) {
  auto kb = KnowledgeBase::OpenMemory(options);
  EXPECT_TRUE(kb.ok()) << kb.status();
  return std::move(kb).value();
}

// The values of variable `var` over all solutions, as text.
std::vector<std::string> Values(const KnowledgeBase& kb,
                                const std::string& goal,
                                const std::string& var,
                                AskOptions options = {}) {
  auto sols = kb.AskAll(goal, options);
  EXPECT_TRUE(sols.ok()) << goal << ": " << sols.status();
  std::vector<std::string> out;
  if (!sols.ok()) return out;
  for (const auto& s : *sols) {
    for (const auto& b : s.bindings) {
      if (b.name == var)
        out.push_back(b.value.kind == Value::Kind::kAtom ? b.value.text : b.value.ToText());
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

bool True(const KnowledgeBase& kb, const std::string& goal, AskOptions options = {}) {
  options.limit = 1;
  auto sols = kb.AskAll(goal, options);
  EXPECT_TRUE(sols.ok()) << goal << ": " << sols.status();
  return sols.ok() && !sols->empty();
}

class CompSpatialFixture : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::exists(Shared("test_comp_spatial.owl"))) {
      GTEST_SKIP() << "../shared/data/knowrob/test_comp_spatial.owl absent";
    }
    kb_ = NewKb();
    ASSERT_TRUE(kb_->Load(Shared("test_comp_spatial.owl")).ok());
    ASSERT_TRUE(kb_->Load(Shared("comp_spatial.owl"), "T").ok());
    ASSERT_TRUE(
        kb_->TellClauses(
               ":- rdf_register_prefix(test_sp, 'http://knowrob.org/kb/test_comp_spatial.owl#').",
               "prefix.pl")
            .ok());
  }
  std::unique_ptr<KnowledgeBase> kb_;
};

struct Case {
  const char* relation;  // holds/2 functor
  const char* property;  // KnowRob computable property
  const char* a;
  const char* b;
};

const Case kCases[] = {
    {"comp_inCenterOf", "inCenterOf", "cup3", "cupboard1"},
    {"in_ContGeneric", "in-ContGeneric", "cup3", "cupboard1"},
    {"comp_inFrontOf", "inFrontOf-Generally", "cup1", "cup2"},
    {"on_Physical", "on-Physical", "cup1", "cupboard1"},
    {"comp_above_of", "aboveOf", "cup1", "cupboard1"},
    {"comp_below_of", "belowOf", "cupboard1", "cup1"},
    {"comp_toTheLeftOf", "toTheLeftOf", "cup2", "cup1"},
    {"comp_toTheRightOf", "toTheRightOf", "cup1", "cup2"},
    {"comp_toTheSideOf", "toTheSideOf", "cup1", "cup2"},
};

TEST_F(CompSpatialFixture, EveryRelationInEveryMode) {
  for (const Case& c : kCases) {
    const std::string a = "test_sp:" + std::string(c.a);
    const std::string b = "test_sp:" + std::string(c.b);
    const std::string rel = c.relation;
    // (+,+)
    EXPECT_TRUE(True(*kb_, "holds(" + rel + "(" + a + ", " + b + "), 1377777000)")) << rel;
    EXPECT_TRUE(True(*kb_, "holds(" + rel + "(" + a + ", " + b + "))")) << rel << " now";
    // (+,-) and (-,+)
    auto seconds = Values(*kb_, "holds(" + rel + "(" + a + ", X), 1377777000)", "X");
    EXPECT_NE(std::find(seconds.begin(), seconds.end(), kSp + c.b), seconds.end()) << rel;
    auto firsts = Values(*kb_, "holds(" + rel + "(X, " + b + "), 1377777000)", "X");
    EXPECT_NE(std::find(firsts.begin(), firsts.end(), kSp + c.a), firsts.end()) << rel;
    // The computable property through rdf_triple, all three modes.
    const std::string p = "knowrob:'" + std::string(c.property) + "'";
    EXPECT_TRUE(True(*kb_, "rdf_triple(" + p + ", " + a + ", " + b + ")")) << c.property;
    auto o = Values(*kb_, "rdf_triple(" + p + ", " + a + ", X)", "X");
    EXPECT_NE(std::find(o.begin(), o.end(), kSp + c.b), o.end()) << c.property;
    auto s = Values(*kb_, "rdf_triple(" + p + ", X, " + b + ")", "X");
    EXPECT_NE(std::find(s.begin(), s.end(), kSp + c.a), s.end()) << c.property;
  }
}

TEST_F(CompSpatialFixture, Negatives) {
  EXPECT_FALSE(True(*kb_, "holds(in_ContGeneric(test_sp:cup1, test_sp:cupboard1), 1377777000)"));
  EXPECT_FALSE(True(*kb_, "holds(in_ContGeneric(test_sp:cup2, test_sp:cupboard1), 1377777000)"));
  EXPECT_FALSE(True(*kb_, "holds(on_Physical(test_sp:cup3, test_sp:cupboard1), 1377777000)"));
  EXPECT_EQ(Values(*kb_, "holds(in_ContGeneric(X, test_sp:cupboard1), 1377777000)", "X"),
            std::vector<std::string>{kSp + "cup3"});
  // Before the perceptions nothing is known.
  EXPECT_FALSE(True(*kb_, "holds(in_ContGeneric(test_sp:cup3, test_sp:cupboard1), 1000)"));
  // All pairs: KnowRob's loose rule also puts cup2 on cup3 (centre above, in its footprint).
  auto pairs = kb_->AskAll(
      "holds(on_Physical(X, Y), 1377777000), rdf_global_id(test_sp:A, X), "
      "rdf_global_id(test_sp:B, Y), P = A-B");
  ASSERT_TRUE(pairs.ok()) << pairs.status();
  std::set<std::string> got;
  for (const auto& s : *pairs) got.insert(s.bindings.back().value.ToText());
  EXPECT_EQ(got, (std::set<std::string>{"cup1-cupboard1", "cup2-cup3", "cup2-cupboard1"}));
}

TEST(KnowRobMapTest, DrawersAreContainersAndHandlesAreParts) {
  if (!fs::exists(Shared("ias_semantic_map.owl"))) GTEST_SKIP() << "../shared/data/knowrob absent";
  auto kb = NewKb();
  ASSERT_TRUE(kb->Load(Shared("knowrob.owl"), "T").ok());
  ASSERT_TRUE(kb->Load(Shared("ias_semantic_map.owl")).ok());
  EXPECT_TRUE(True(*kb, "rdfs_subclass_of(knowrob:'Drawer', knowrob:'Container')"));
  auto drawers = Values(*kb, "rdfs_individual_of(D, knowrob:'Drawer')", "D");
  ASSERT_GT(drawers.size(), 5u);
  EXPECT_EQ(
      Values(*kb,
             "rdfs_individual_of(D, knowrob:'Drawer'), rdfs_individual_of(D, knowrob:'Container')",
             "D"),
      drawers);
  // drawer1's handle sits on its front door: found through properPhysicalParts, transitively.
  auto handles = Values(*kb,
                        "owl_has('http://knowrob.org/kb/ias_semantic_map.owl#drawer1', "
                        "knowrob:properPhysicalParts, H), rdfs_individual_of(H, knowrob:'Handle')",
                        "H");
  EXPECT_EQ(handles.size(), 1u);
  EXPECT_TRUE(Values(*kb,
                     "rdf_has('http://knowrob.org/kb/ias_semantic_map.owl#drawer1', "
                     "knowrob:properPhysicalParts, H), rdfs_individual_of(H, knowrob:'Handle')",
                     "H")
                  .empty());
  // Its pose reads back as written (m03 of its rotation matrix).
  auto x = Values(
      *kb,
      "latest_detection_of_instance('http://knowrob.org/kb/ias_semantic_map.owl#drawer1', D), "
      "rdf_has(D, knowrob:eventOccursAt, M), rdf_has(M, knowrob:m03, literal(type(_, X)))",
      "X");
  ASSERT_EQ(x.size(), 1u);
  auto pose = kb->AskAll(
      "current_object_pose('http://knowrob.org/kb/ias_semantic_map.owl#drawer1', P), nth0(3, P, "
      "X)");
  ASSERT_TRUE(pose.ok()) << pose.status();
  ASSERT_EQ(pose->size(), 1u);
  EXPECT_NEAR(pose->at(0).bindings[1].value.real, std::stod(x[0]), 1e-9);
}

// An object moved three times: each relation answers correctly before,
// between and after its perceptions.
TEST(PastTimeTest, ObjectMovedThreeTimes) {
  auto kb = NewKb();
  const std::string box = kKo + "Box1";
  const std::string cup = kKo + "CupA";
  ASSERT_TRUE(
      kb->TellRdf("@prefix k: <" + kKo +
                  "> .\n"
                  "k:Box1 k:depthOfObject 1.0 ; k:widthOfObject 1.0 ; k:heightOfObject 1.0 .\n"
                  "k:CupA k:depthOfObject 0.1 ; k:widthOfObject 0.1 ; k:heightOfObject 0.1 .\n")
          .ok());
  auto at = [](double x, double y, double z) {
    return std::array<double, 16>{1, 0, 0, x, 0, 1, 0, y, 0, 0, 1, z, 0, 0, 0, 1};
  };
  ASSERT_TRUE(kb->Perceive(box, at(0, 0, 0.5), 100).ok());
  ASSERT_TRUE(kb->Perceive(cup, at(0, 0, 0.5), 100).ok());   // inside
  ASSERT_TRUE(kb->Perceive(cup, at(0, 0, 1.05), 200).ok());  // on top
  ASSERT_TRUE(kb->Perceive(cup, at(3, 0, 0.5), 300).ok());   // away, in front
  const std::string in = "holds(in_ContGeneric(knowrob:'CupA', knowrob:'Box1'), ";
  const std::string on = "holds(on_Physical(knowrob:'CupA', knowrob:'Box1'), ";
  const std::string front = "holds(comp_inFrontOf(knowrob:'CupA', knowrob:'Box1'), ";
  EXPECT_FALSE(True(*kb, in + "50)"));
  EXPECT_TRUE(True(*kb, in + "100)"));
  EXPECT_TRUE(True(*kb, in + "199.9)"));
  EXPECT_FALSE(True(*kb, on + "150)"));
  EXPECT_FALSE(True(*kb, in + "200)"));
  EXPECT_TRUE(True(*kb, on + "250)"));
  EXPECT_FALSE(True(*kb, front + "250)"));
  EXPECT_TRUE(True(*kb, front + "300)"));
  EXPECT_TRUE(True(*kb, front + "1.0e12)"));
  EXPECT_FALSE(True(*kb, on + "300)"));
  EXPECT_TRUE(True(*kb, "holds(comp_inFrontOf(knowrob:'CupA', knowrob:'Box1'))"));
  AskOptions at250;
  at250.time = 250.0;
  EXPECT_TRUE(True(*kb, "holds(on_Physical(knowrob:'CupA', knowrob:'Box1'))", at250));
  // The detection valid at a time, and the chain of detections.
  auto d = Values(*kb, "object_detection(knowrob:'CupA', 250, D)", "D");
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0], kKo + "SemanticMapPerception_CupA_200");
  EXPECT_EQ(Values(*kb, "rdf_has(knowrob:'CupA', knowrob:latestDetectionOfObject, D)", "D"),
            std::vector<std::string>{kKo + "SemanticMapPerception_CupA_300"});
  EXPECT_EQ(
      Values(
          *kb,
          "rdf_has(knowrob:'SemanticMapPerception_CupA_300', knowrob:previousDetectionOfObject, D)",
          "D"),
      std::vector<std::string>{kKo + "SemanticMapPerception_CupA_200"});
  // perceive/3 from Prolog, translation + quaternion form.
  ASSERT_TRUE(True(*kb, "perceive(knowrob:'CupA', [0,0,0.5]-[0,0,0,1], 400)"));
  EXPECT_TRUE(True(*kb, in + "400)"));
}

TEST(UnitsKbTest, ConvertsUnitTypedLiterals) {
  auto kb = NewKb();
  auto f = Values(*kb,
                  "convert_to_unit(literal(type('http://qudt.org/vocab/unit#Centimeter', '12.0')), "
                  "'http://qudt.org/vocab/unit#Foot', F)",
                  "F");
  ASSERT_EQ(f.size(), 1u);
  EXPECT_NEAR(std::stod(f[0]), 0.3937007874, 1e-9);
  ASSERT_TRUE(kb->TellRdf("<" + kKo + "Door9> <" + kKo +
                          "widthOfObject> \"60.0\"^^<http://qudt.org/vocab/unit#Centimeter> .")
                  .ok());
  auto w = Values(*kb, "object_extents(knowrob:'Door9', _, W, _)", "W");
  // Door9 has only a width: no dimensions triple (all three are needed).
  EXPECT_TRUE(w.empty());
  auto si = Values(*kb, "rdf_has_value(knowrob:'Door9', knowrob:widthOfObject, W)", "W");
  ASSERT_EQ(si.size(), 1u);
  EXPECT_NEAR(std::stod(si[0]), 0.6, 1e-12);
  auto bad = kb->AskAll(
      "convert_to_unit(literal(type('http://qudt.org/vocab/unit#Centimeter', '1')), "
      "'http://qudt.org/vocab/unit#Kilogram', F)");
  EXPECT_FALSE(bad.ok());
}

TEST(KnowledgeBaseTest, RulesPersistAndSyntaxErrorsNameTheLine) {
  const fs::path dir = fs::temp_directory_path() / ("somkb_reason_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path db = dir / "kb.db";
  {
    auto kb = KnowledgeBase::Open(db);
    ASSERT_TRUE(kb.ok()) << kb.status();
    ASSERT_TRUE((*kb)->TellClauses("likes(robot, cups).\n", "likes.pl").ok());
    Status bad = (*kb)->TellClauses("ok(1).\nbroken(( .\n", "bad.pl");
    EXPECT_EQ(bad.code(), StatusCode::kInvalidArgument);
    EXPECT_NE(bad.message().find("bad.pl:2"), std::string::npos) << bad.message();
    EXPECT_FALSE(True(**kb, "catch(ok(1), _, fail)"));
    ASSERT_TRUE((*kb)
                    ->Tell({{store::Term::Iri(kKo + "Cup1"),
                             store::Term::Iri("http://www.w3.org/1999/02/22-rdf-syntax-ns#type"),
                             store::Term::Iri(kKo + "Cup")}})
                    .ok());
  }
  auto kb = KnowledgeBase::Open(db);
  ASSERT_TRUE(kb.ok()) << kb.status();
  EXPECT_TRUE(True(**kb, "likes(robot, cups)"));
  EXPECT_TRUE(True(**kb, "rdfs_individual_of(knowrob:'Cup1', knowrob:'Cup')"));
  auto err = (*kb)->Ask("rdf_has(X, ");
  EXPECT_FALSE(err.ok());
  fs::remove_all(dir);
}

// perceive/3 with a 16-number row-major pose writes what KnowRob writes: a
// SemanticMapPerception, a RotationMatrix3D with m00..m33, a TimePoint named
// timepoint_<seconds>; and the translation + quaternion form gives the same box.
TEST(PerceiveTest, SixteenNumbersAndQuaternionFormsAreKnowRobPerceptions) {
  auto kb = NewKb();
  ASSERT_TRUE(
      kb->TellRdf("@prefix k: <" + kKo +
                  "> .\n"
                  "k:Box2 k:depthOfObject 1.0 ; k:widthOfObject 0.5 ; k:heightOfObject 1.0 .\n")
          .ok());
  // 90 degrees about z, at (1, 2, 0.5).
  ASSERT_TRUE(True(*kb, "perceive(knowrob:'Box2', [0,-1,0,1, 1,0,0,2, 0,0,1,0.5, 0,0,0,1], 1000)"));
  const std::string d = "'" + kKo + "SemanticMapPerception_Box2_1000'";
  EXPECT_TRUE(True(*kb, "rdfs_individual_of(" + d + ", knowrob:'SemanticMapPerception')"));
  EXPECT_TRUE(True(*kb, "rdf_has(" + d + ", knowrob:objectActedOn, knowrob:'Box2')"));
  EXPECT_EQ(Values(*kb, "rdf_has(" + d + ", knowrob:startTime, T)", "T"),
            std::vector<std::string>{kKo + "timepoint_1000"});
  EXPECT_TRUE(True(*kb, "rdf_has(" + d +
                            ", knowrob:eventOccursAt, M), "
                            "rdfs_individual_of(M, knowrob:'RotationMatrix3D')"));
  // Every m_rc is written; m01 = -1, m03 = 1, m13 = 2, m23 = 0.5.
  const char* names[] = {"m00", "m01", "m02", "m03", "m10", "m11", "m12", "m13",
                         "m20", "m21", "m22", "m23", "m30", "m31", "m32", "m33"};
  const double want[] = {0, -1, 0, 1, 1, 0, 0, 2, 0, 0, 1, 0.5, 0, 0, 0, 1};
  for (int i = 0; i < 16; ++i) {
    auto v = Values(*kb,
                    "rdf_has(" + d + ", knowrob:eventOccursAt, M), rdf_has_value(M, knowrob:" +
                        names[i] + ", V)",
                    "V");
    ASSERT_EQ(v.size(), 1u) << names[i];
    EXPECT_NEAR(std::stod(v[0]), want[i], 1e-12) << names[i];
  }
  auto pose = Values(*kb, "object_pose_at_time(knowrob:'Box2', 1000, P), nth0(3, P, X)", "X");
  ASSERT_EQ(pose.size(), 1u);
  EXPECT_NEAR(std::stod(pose[0]), 1.0, 1e-12);
  // The box is turned: a point 0.4 m along world y from its centre is inside
  // (its 1.0 m depth now runs along y), 0.4 m along x is not (width 0.5).
  ASSERT_TRUE(
      kb->TellRdf("@prefix k: <" + kKo +
                  "> .\n"
                  "k:Pea1 k:depthOfObject 0.02 ; k:widthOfObject 0.02 ; k:heightOfObject 0.02 .\n"
                  "k:Pea2 k:depthOfObject 0.02 ; k:widthOfObject 0.02 ; k:heightOfObject 0.02 .\n")
          .ok());
  ASSERT_TRUE(True(*kb, "perceive(knowrob:'Pea1', [1, 2.4, 0.5]-[0,0,0,1], 1000)"));
  ASSERT_TRUE(True(*kb, "perceive(knowrob:'Pea2', [1.4, 2, 0.5]-[0,0,0,1], 1000)"));
  EXPECT_TRUE(True(*kb, "holds(in_ContGeneric(knowrob:'Pea1', knowrob:'Box2'), 1000)"));
  EXPECT_FALSE(True(*kb, "holds(in_ContGeneric(knowrob:'Pea2', knowrob:'Box2'), 1000)"));
  // The same pose as translation + quaternion (z-rotation by 90 degrees).
  ASSERT_TRUE(True(
      *kb,
      "perceive(knowrob:'Box2', [1,2,0.5]-[0,0,0.7071067811865476,0.7071067811865476], 2000)"));
  auto m01 = Values(*kb, "object_pose_at_time(knowrob:'Box2', 2000, P), nth0(1, P, X)", "X");
  ASSERT_EQ(m01.size(), 1u);
  EXPECT_NEAR(std::stod(m01[0]), -1.0, 1e-12);
  EXPECT_EQ(Values(*kb, "latest_detection_of_instance(knowrob:'Box2', D)", "D"),
            std::vector<std::string>{kKo + "SemanticMapPerception_Box2_2000"});
  // A pose of the wrong length is an error, not a silent identity.
  auto bad = kb->AskAll("perceive(knowrob:'Box2', [1,2,3], 3000)");
  EXPECT_FALSE(bad.ok() && !bad->empty());
}

// object_detection(Obj, T, D): D is valid from its start (inclusive) until the
// start of Obj's next perception (exclusive), for every perception, not only
// the newest one.
TEST(PerceiveTest, ObjectDetectionIsStartInclusiveNextExclusive) {
  auto kb = NewKb();
  for (int t : {100, 200, 300}) {
    ASSERT_TRUE(True(*kb, "perceive(knowrob:'CupB', [0,0," + std::to_string(t) + "]-[0,0,0,1], " +
                              std::to_string(t) + ")"));
  }
  auto at = [&](const std::string& t) {
    return Values(*kb, "object_detection(knowrob:'CupB', " + t + ", D)", "D");
  };
  const std::string p = kKo + "SemanticMapPerception_CupB_";
  EXPECT_TRUE(at("99.999").empty());
  EXPECT_EQ(at("100"), std::vector<std::string>{p + "100"});
  EXPECT_EQ(at("199.999"), std::vector<std::string>{p + "100"});
  EXPECT_EQ(at("200"), std::vector<std::string>{p + "200"});
  EXPECT_EQ(at("299.5"), std::vector<std::string>{p + "200"});
  EXPECT_EQ(at("300"), std::vector<std::string>{p + "300"});
  EXPECT_EQ(at("1.0e9"), std::vector<std::string>{p + "300"});
  // A TimePoint IRI works as the time too.
  EXPECT_EQ(at("knowrob:timepoint_250"), std::vector<std::string>{p + "200"});
}

// A rotated cupboard: the default (oriented) semantics answers exactly, and
// KnowRob's axis-aligned reading is only given when asked for by name.
TEST(RotatedCupboardTest, DefaultAnswerIsExactAndAabbIsExplicit) {
  auto kb = NewKb();
  ASSERT_TRUE(
      kb->TellRdf("@prefix k: <" + kKo +
                  "> .\n"
                  "k:CupboardR k:depthOfObject 2.0 ; k:widthOfObject 0.4 ; k:heightOfObject 1.0 .\n"
                  "k:CupIn k:depthOfObject 0.1 ; k:widthOfObject 0.1 ; k:heightOfObject 0.1 .\n"
                  "k:CupOut k:depthOfObject 0.1 ; k:widthOfObject 0.1 ; k:heightOfObject 0.1 .\n")
          .ok());
  // Yaw 45 degrees: quaternion (0, 0, sin(pi/8), cos(pi/8)).
  ASSERT_TRUE(True(
      *kb,
      "perceive(knowrob:'CupboardR', [0,0,0.5]-[0,0,0.3826834323650898,0.9238795325112867], 10)"));
  ASSERT_TRUE(True(
      *kb,
      "perceive(knowrob:'CupIn', [0.6,0.6,0.5]-[0,0,0.3826834323650898,0.9238795325112867], 10)"));
  ASSERT_TRUE(True(*kb, "perceive(knowrob:'CupOut', [0.9,0,0.5]-[0,0,0,1], 10)"));
  const std::string in = "in_ContGeneric(knowrob:'CupIn', knowrob:'CupboardR')";
  const std::string out = "in_ContGeneric(knowrob:'CupOut', knowrob:'CupboardR')";
  EXPECT_TRUE(True(*kb, "holds(" + in + ", 10)"));
  EXPECT_FALSE(True(*kb, "holds(" + out + ", 10)"));
  EXPECT_TRUE(True(*kb, "holds_oriented(" + in + ", 10)"));
  EXPECT_FALSE(True(*kb, "holds_oriented(" + out + ", 10)"));
  EXPECT_TRUE(
      True(*kb, "rdf_triple(knowrob:'in-ContGeneric', knowrob:'CupIn', knowrob:'CupboardR')", [] {
        AskOptions o;
        o.time = 10.0;
        return o;
      }()));
  // KnowRob's axis-aligned reading differs, and is only used when named.
  EXPECT_FALSE(True(*kb, "holds_aabb(" + in + ", 10)"));
  EXPECT_TRUE(True(*kb, "holds_aabb(" + out + ", 10)"));
  AskOptions aabb;
  aabb.semantics = geometry::Semantics::kKnowRobAabb;
  EXPECT_TRUE(True(*kb, "holds(" + out + ", 10)", aabb));
  // Unbound: the oriented answer lists only the cup really inside.
  EXPECT_EQ(Values(*kb, "holds(in_ContGeneric(X, knowrob:'CupboardR'), 10)", "X"),
            std::vector<std::string>{kKo + "CupIn"});
}

// knowrob_map_tools' predicates on the demo kitchen (data/kitchen.ttl).
TEST(MapToolsTest, RootsChildrenDimensionsTypesLabelsArticulation) {
  auto kb = NewKb();
  ASSERT_TRUE(kb->Load(fs::path(SOMKB_SOURCE_DIR) / "data" / "kitchen.ttl").ok());
  auto roots = Values(*kb, "map_root_objects(knowrob:'DemoKitchenMap', Os), member(O, Os)", "O");
  auto has = [](const std::vector<std::string>& v, const std::string& x) {
    return std::find(v.begin(), v.end(), x) != v.end();
  };
  EXPECT_TRUE(has(roots, kKo + "Cupboard1"));
  EXPECT_TRUE(has(roots, kKo + "Cabinet1"));
  EXPECT_TRUE(has(roots, kKo + "Cup67"));
  EXPECT_FALSE(has(roots, kKo + "Door1"));    // part of Cupboard1
  EXPECT_FALSE(has(roots, kKo + "Handle1"));  // part of Door1
  EXPECT_FALSE(has(roots, kKo + "Drawer3"));  // part of Cabinet1
  // KnowRob's map_child_objects/2: parts of parts, joints left out;
  // map_direct_parts/2: direct parts, joints included.
  auto children = kb->AskAll("map_child_objects(knowrob:'Door1', Cs)");
  ASSERT_TRUE(children.ok() && children->size() == 1u);
  EXPECT_EQ(children->at(0).bindings[0].value.ToText(), "['" + kKo + "Handle1']");
  auto direct = kb->AskAll("map_direct_parts(knowrob:'Door1', Cs)");
  ASSERT_TRUE(direct.ok() && direct->size() == 1u);
  EXPECT_EQ(direct->at(0).bindings[0].value.ToText(),
            "['" + kKo + "Handle1', '" + kKo + "Hinge1']");
  EXPECT_EQ(Values(*kb, "map_child_objects(knowrob:'Cabinet1', Cs)", "Cs"),
            std::vector<std::string>{"['" + kKo + "Drawer1', '" + kKo + "Drawer2', '" + kKo +
                                     "Drawer3', '" + kKo + "Handle2', '" + kKo + "Handle3', '" +
                                     kKo + "Handle4']"});
  auto cab = kb->AskAll("map_direct_parts(knowrob:'Cabinet1', Cs)");
  ASSERT_TRUE(cab.ok() && cab->size() == 1u);
  EXPECT_EQ(cab->at(0).bindings[0].value.args.size(), 3u);  // Drawer1..3, not their handles
  EXPECT_FALSE(True(*kb, "map_child_objects(knowrob:'Handle1', _)"));  // setof: no parts, no answer
  // Width (y), depth (x), height (z): Handle2 is 0.04 deep, 0.20 wide, 0.02 high.
  auto dims = kb->AskAll("map_object_dimensions(knowrob:'Handle2', W, D, H)");
  ASSERT_TRUE(dims.ok() && dims->size() == 1u) << dims.status();
  EXPECT_NEAR(dims->at(0).bindings[0].value.real, 0.20, 1e-6);
  EXPECT_NEAR(dims->at(0).bindings[1].value.real, 0.04, 1e-6);
  EXPECT_NEAR(dims->at(0).bindings[2].value.real, 0.02, 1e-6);
  auto od = kb->AskAll("object_extents(knowrob:'Handle2', D, W, H)");
  ASSERT_TRUE(od.ok() && od->size() == 1u);
  EXPECT_NEAR(od->at(0).bindings[0].value.real, 0.04, 1e-6);  // depth = x extent
  EXPECT_NEAR(od->at(0).bindings[1].value.real, 0.20, 1e-6);  // width = y extent
  // KnowRob's object_dimensions/4: the literals' lexical forms, as atoms.
  EXPECT_EQ(Values(*kb, "object_dimensions(knowrob:'Handle2', D, W, H), atom(D)", "W"),
            std::vector<std::string>{"0.2"});
  EXPECT_TRUE(True(*kb, "object_dimensions(knowrob:'Handle2', '0.04', '0.2', '0.02')"));
  EXPECT_EQ(Values(*kb, "map_object_type(knowrob:'Drawer1', C)", "C"),
            std::vector<std::string>{kKo + "Drawer"});
  EXPECT_EQ(Values(*kb, "map_object_label(knowrob:'Cupboard1', L)", "L"),
            std::vector<std::string>{"cupboard left of the drawers"});
  // Articulation as data.
  EXPECT_TRUE(True(*kb, "rdf_has(knowrob:'Door1', knowrob:hingedTo, knowrob:'Cupboard1')"));
  EXPECT_TRUE(True(
      *kb, "rdf_has(knowrob:'Drawer3', knowrob:prismaticallyConnectedTo, knowrob:'Cabinet1')"));
  auto limits = kb->AskAll("joint_limits(knowrob:'Hinge1', Min, Max)");
  ASSERT_TRUE(limits.ok() && limits->size() == 1u);
  EXPECT_NEAR(limits->at(0).bindings[1].value.real, 1.5707963, 1e-6);
  auto traj = kb->AskAll("opening_trajectory(knowrob:'Drawer3', Ps), length(Ps, N)");
  ASSERT_TRUE(traj.ok() && traj->size() == 1u);
  EXPECT_EQ(traj->at(0).bindings[1].value.integer, 4);
  auto first = Values(*kb, "opening_trajectory(knowrob:'Cupboard1', [[X, _, _]|_])", "X");
  ASSERT_EQ(first.size(), 1u);
  EXPECT_NEAR(std::stod(first[0]), 0.64, 1e-6);
}

// Answers that cannot be detached as a tree (cyclic, or deeper than
// Value::kMaxDepth) come back as their text, never a crash or a hang.
TEST(AnswerValueTest, CyclicAndVeryDeepBindingsAreRenderedFinitely) {
  KbOptions options;
  options.load_ontology = false;
  options.consult_rules = false;
  auto kb = KnowledgeBase::OpenMemory(options);
  ASSERT_TRUE(kb.ok()) << kb.status().ToString();
  auto cyclic = (*kb)->AskAll("X = f(X), Y = g(X, a), Z = [1, 2]");
  ASSERT_TRUE(cyclic.ok()) << cyclic.status().ToString();
  ASSERT_EQ(cyclic->size(), 1u);
  const auto& b = (*cyclic)[0].bindings;
  ASSERT_EQ(b.size(), 3u);
  // Cyclic bindings come back in SWI-Prolog's finite @(Template, Substitutions) form.
  EXPECT_EQ(b[0].value.kind, Value::Kind::kCompound);
  EXPECT_EQ(b[0].value.text, "@");
  EXPECT_NE(b[0].value.ToJson().find("\"functor\":\"f\""), std::string::npos)
      << b[0].value.ToJson();
  EXPECT_EQ(b[1].value.text, "@");
  EXPECT_EQ(b[2].value.kind, Value::Kind::kList);  // acyclic siblings stay trees

  // f(f(...f(a)...)) 20,000 deep: the part past kMaxDepth is text.
  auto deep = (*kb)->AskAll("length(L, 20000), foldl([_, A, f(A)]>>true, L, a, T)");
  ASSERT_TRUE(deep.ok()) << deep.status().ToString();
  ASSERT_EQ(deep->size(), 1u);
  const Value* v = nullptr;
  for (const auto& binding : (*deep)[0].bindings)
    if (binding.name == "T") v = &binding.value;
  ASSERT_NE(v, nullptr);
  int depth = 0;
  while (v->kind == Value::Kind::kCompound) {
    v = &v->args[0];
    ++depth;
  }
  EXPECT_EQ(v->kind, Value::Kind::kTerm);
  EXPECT_GT(depth, Value::kMaxDepth - 1);
  EXPECT_NE(v->text.find("f(f("), std::string::npos);
}

}  // namespace
}  // namespace somkb::reason
