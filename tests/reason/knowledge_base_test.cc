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
std::vector<std::string> Values(const KnowledgeBase& kb, const std::string& goal,
                                const std::string& var, AskOptions options = {}) {
  auto sols = kb.AskAll(goal, options);
  EXPECT_TRUE(sols.ok()) << goal << ": " << sols.status();
  std::vector<std::string> out;
  if (!sols.ok()) return out;
  for (const auto& s : *sols) {
    for (const auto& b : s.bindings) {
      if (b.name == var) out.push_back(b.value.kind == Value::Kind::kAtom ? b.value.text : b.value.ToText());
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
    ASSERT_TRUE(kb_->TellClauses(":- rdf_register_prefix(test_sp, 'http://knowrob.org/kb/test_comp_spatial.owl#').",
                                 "prefix.pl").ok());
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
  auto pairs = kb_->AskAll("holds(on_Physical(X, Y), 1377777000), rdf_global_id(test_sp:A, X), "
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
  EXPECT_EQ(Values(*kb, "rdfs_individual_of(D, knowrob:'Drawer'), rdfs_individual_of(D, knowrob:'Container')", "D"),
            drawers);
  // drawer1's handle sits on its front door: found through properPhysicalParts, transitively.
  auto handles = Values(*kb,
                        "owl_has('http://knowrob.org/kb/ias_semantic_map.owl#drawer1', "
                        "knowrob:properPhysicalParts, H), rdfs_individual_of(H, knowrob:'Handle')",
                        "H");
  EXPECT_EQ(handles.size(), 1u);
  EXPECT_TRUE(Values(*kb, "rdf_has('http://knowrob.org/kb/ias_semantic_map.owl#drawer1', "
                          "knowrob:properPhysicalParts, H), rdfs_individual_of(H, knowrob:'Handle')",
                     "H").empty());
  // Its pose reads back as written (m03 of its rotation matrix).
  auto x = Values(*kb,
                  "latest_detection_of_instance('http://knowrob.org/kb/ias_semantic_map.owl#drawer1', D), "
                  "rdf_has(D, knowrob:eventOccursAt, M), rdf_has(M, knowrob:m03, literal(type(_, X)))",
                  "X");
  ASSERT_EQ(x.size(), 1u);
  auto pose = kb->AskAll(
      "current_object_pose('http://knowrob.org/kb/ias_semantic_map.owl#drawer1', P), nth0(3, P, X)");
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
  ASSERT_TRUE(kb->TellRdf("@prefix k: <" + kKo + "> .\n"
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
  EXPECT_EQ(Values(*kb, "rdf_has(knowrob:'SemanticMapPerception_CupA_300', knowrob:previousDetectionOfObject, D)", "D"),
            std::vector<std::string>{kKo + "SemanticMapPerception_CupA_200"});
  // perceive/3 from Prolog, translation + quaternion form.
  ASSERT_TRUE(True(*kb, "perceive(knowrob:'CupA', [0,0,0.5]-[0,0,0,1], 400)"));
  EXPECT_TRUE(True(*kb, in + "400)"));
}

TEST(UnitsKbTest, ConvertsUnitTypedLiterals) {
  auto kb = NewKb();
  auto f = Values(*kb, "convert_to_unit(literal(type('http://qudt.org/vocab/unit#Centimeter', '12.0')), "
                       "'http://qudt.org/vocab/unit#Foot', F)", "F");
  ASSERT_EQ(f.size(), 1u);
  EXPECT_NEAR(std::stod(f[0]), 0.3937007874, 1e-9);
  ASSERT_TRUE(kb->TellRdf("<" + kKo + "Door9> <" + kKo + "widthOfObject> \"60.0\"^^<http://qudt.org/vocab/unit#Centimeter> .").ok());
  auto w = Values(*kb, "object_dimensions(knowrob:'Door9', _, W, _)", "W");
  // Door9 has only a width: no dimensions triple (all three are needed).
  EXPECT_TRUE(w.empty());
  auto si = Values(*kb, "rdf_has_value(knowrob:'Door9', knowrob:widthOfObject, W)", "W");
  ASSERT_EQ(si.size(), 1u);
  EXPECT_NEAR(std::stod(si[0]), 0.6, 1e-12);
  auto bad = kb->AskAll("convert_to_unit(literal(type('http://qudt.org/vocab/unit#Centimeter', '1')), "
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
    ASSERT_TRUE((*kb)->Tell({{store::Term::Iri(kKo + "Cup1"), store::Term::Iri("http://www.w3.org/1999/02/22-rdf-syntax-ns#type"),
                              store::Term::Iri(kKo + "Cup")}}).ok());
  }
  auto kb = KnowledgeBase::Open(db);
  ASSERT_TRUE(kb.ok()) << kb.status();
  EXPECT_TRUE(True(**kb, "likes(robot, cups)"));
  EXPECT_TRUE(True(**kb, "rdfs_individual_of(knowrob:'Cup1', knowrob:'Cup')"));
  auto err = (*kb)->Ask("rdf_has(X, ");
  EXPECT_FALSE(err.ok());
  fs::remove_all(dir);
}

}  // namespace
}  // namespace somkb::reason
