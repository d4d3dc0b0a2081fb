// SPDX-License-Identifier: BSD-3-Clause
//
// The interpreted map in the KB: KnowRob's map predicates answer with the
// interpretation's counts, a re-import perceives the same objects again, a
// cup in a drawer is in_ContGeneric of it, and the asserted map survives
// `somkb export` + `somkb load`.
#include "somkb/mapping/interpret_kb.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "mapping/test_util.h"
#include "somkb/mapping/capture.h"
#include "somkb/mapping/interpret.h"
#include "somkb/reason/knowledge_base.h"
#include "somkb/sim/simulator.h"
#include "somkb/som/writer.h"
#include "somkb/store/triple_store.h"

namespace somkb::mapping {
namespace {

namespace fs = std::filesystem;
const std::string kKr = "http://knowrob.org/kb/knowrob.owl#";

std::size_t Count(const reason::KnowledgeBase& kb, const std::string& goal) {
  auto s = kb.AskAll(goal);
  EXPECT_TRUE(s.ok()) << goal << ": " << s.status();
  return s.ok() ? s->size() : 0;
}

// The length of the list bound to L by `goal`.
std::size_t ListLength(const reason::KnowledgeBase& kb, const std::string& goal) {
  auto s = kb.AskAll(goal);
  EXPECT_TRUE(s.ok()) << goal << ": " << s.status();
  if (!s.ok() || s->size() != 1) {
    ADD_FAILURE() << goal << ": not one solution";
    return 0;
  }
  const reason::Value& l = s->front().bindings.back().value;
  EXPECT_EQ(l.kind, reason::Value::Kind::kList) << goal;
  return l.args.size();
}

// A small simulated kitchen (seed 1: 7 of its 15 interpreted fronts are
// drawers), interpreted at its true poses.
class InterpretKbTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new test_support::TempDir("interpret_kb");
    options_ = test_support::SmallSimOptions(dir_->path() / "cap", 640, 16, 1, 0);
    auto map = test_support::SimulateAndInterpret(options_);
    ASSERT_TRUE(map.ok()) << map.status();
    map_ = new SemanticMap(std::move(map).value());
  }
  static void TearDownTestSuite() {
    delete map_;
    delete dir_;
  }
  static test_support::TempDir* dir_;
  static sim::SimulatorOptions options_;
  static SemanticMap* map_;
};
test_support::TempDir* InterpretKbTest::dir_ = nullptr;
sim::SimulatorOptions InterpretKbTest::options_;
SemanticMap* InterpretKbTest::map_ = nullptr;

RecordMapOptions Named(const std::string& name) {
  RecordMapOptions o;
  o.name = name;
  return o;
}

std::unique_ptr<reason::KnowledgeBase> KbWithMap(const std::string& map) {
  auto kb = reason::KnowledgeBase::OpenMemory();
  EXPECT_TRUE(kb.ok()) << kb.status();
  EXPECT_TRUE((*kb)
                  ->Record([&](som::Writer& w) {
                    w.Map(map);
                    return Status::Ok();
                  })
                  .ok());
  return std::move(kb).value();
}

TEST_F(InterpretKbTest, MapPredicatesAnswerWithTheInterpretationsCounts) {
  ASSERT_TRUE(map_);
  const SemanticMap& m = *map_;
  std::size_t drawers = 0, supports = 0, orphan_fronts = 0, orphan_handles = 0;
  for (const auto& f : m.fronts) drawers += f.klass == FrontClass::kDrawer;
  for (const auto& p : m.planes) supports += p.klass == PlaneClass::kSupport;
  std::vector<bool> in_cabinet(m.fronts.size(), false);
  for (const auto& c : m.cabinets)
    for (int f : c.fronts) in_cabinet[f] = true;
  for (bool b : in_cabinet) orphan_fronts += !b;
  for (const auto& h : m.handles) orphan_handles += h.front < 0;
  ASSERT_GT(drawers, 0u) << "the small kitchen should show a drawer";
  ASSERT_GT(m.cabinets.size(), 0u);

  const std::string map_iri = kKr + "SemanticEnvironmentMap_test";
  auto kb = KbWithMap(map_iri);
  auto rec = RecordSemanticMap(*kb, m, map_iri, 100.0, Named("test"));
  ASSERT_TRUE(rec.ok()) << rec.status();
  EXPECT_EQ(rec->reperceived, 0u);
  EXPECT_EQ(rec->created,
            m.cabinets.size() + m.fronts.size() + m.handles.size() + supports + m.objects.size());
  EXPECT_EQ(rec->supports.size(), supports);
  EXPECT_FALSE(rec->room_transform.empty());

  EXPECT_EQ(ListLength(*kb, "map_root_objects('" + map_iri + "', L)"),
            m.cabinets.size() + supports + orphan_fronts + orphan_handles + m.objects.size());
  for (std::size_t c = 0; c < m.cabinets.size(); ++c)
    EXPECT_EQ(ListLength(*kb, "map_direct_parts('" + rec->cabinets[c] + "', L)"),
              m.cabinets[c].fronts.size());
  for (std::size_t f = 0; f < m.fronts.size(); ++f) {
    // A front's children are its handles and its joint hypothesis (object_joint/3).
    const std::size_t joints = Count(*kb, "rdf_has('" + rec->fronts[f] + "', '" + kKr +
                                              "properPhysicalParts', J), rdfs_individual_of(J, '" +
                                              kKr + "Joint-Physical')");
    EXPECT_EQ(ListLength(*kb, "map_direct_parts('" + rec->fronts[f] + "', L)"),
              m.fronts[f].handles.size() + joints);
  }
  EXPECT_EQ(Count(*kb, "rdfs_individual_of(X, knowrob:'Drawer')"), drawers);
  EXPECT_EQ(Count(*kb, "rdfs_individual_of(X, '" + kKr + "Handle')"), m.handles.size());
  EXPECT_EQ(Count(*kb, "rdf_has(X, '" + kKr + "describedInMap', '" + map_iri +
                           "'), object_extents(X, D, W, H)"),
            rec->created);
  // Every drawer and (hinge-known) door has its joint hypothesis.
  EXPECT_EQ(Count(*kb, "rdf_has(X, '" + kKr + "prismaticallyConnectedTo', C)"), drawers);

  // A drawer's box reaches behind its front: a cup in it is in_ContGeneric of it.
  std::size_t d = 0;
  while (m.fronts[d].klass != FrontClass::kDrawer) ++d;
  const Front& drawer = m.fronts[d];
  Eigen::Isometry3d T_cup = Eigen::Isometry3d::Identity();
  T_cup.translation() = drawer.T_world_front.translation() -
                        drawer.T_world_front.linear().col(2) * 0.15 -
                        drawer.T_world_front.linear().col(1) * (drawer.height / 4);
  const std::string cup = kKr + "Cup_test";
  ASSERT_TRUE(kb->Record([&](som::Writer& w) -> Status {
                  w.Individual(cup, kKr + "Cup");
                  SOMKB_RETURN_IF_ERROR(w.Dimensions(cup, 0.06, 0.06, 0.05));
                  return w.Perception(cup, T_cup, 150.0).status();
                }).ok());
  EXPECT_EQ(Count(*kb, "in_ContGeneric('" + cup + "', '" + rec->fronts[d] + "')"), 1u);
}

TEST_F(InterpretKbTest, ReimportPerceivesTheSameDrawersAgain) {
  ASSERT_TRUE(map_);
  std::size_t drawers = 0;
  for (const auto& f : map_->fronts) drawers += f.klass == FrontClass::kDrawer;
  const std::string map_iri = kKr + "SemanticEnvironmentMap_test";
  auto kb = KbWithMap(map_iri);
  auto first = RecordSemanticMap(*kb, *map_, map_iri, 100.0, Named("test"));
  ASSERT_TRUE(first.ok()) << first.status();
  auto second = RecordSemanticMap(*kb, *map_, map_iri, 200.0, Named("test"));
  ASSERT_TRUE(second.ok()) << second.status();
  EXPECT_EQ(second->created, 0u);
  EXPECT_EQ(second->reperceived, first->created);
  EXPECT_EQ(second->fronts, first->fronts);
  EXPECT_EQ(second->joints.size(), 0u);
  EXPECT_EQ(Count(*kb, "rdfs_individual_of(X, knowrob:'Drawer')"), drawers);
  for (std::size_t f = 0; f < map_->fronts.size(); ++f) {
    if (map_->fronts[f].klass != FrontClass::kDrawer) continue;
    EXPECT_EQ(Count(*kb, "rdf_has(P, '" + kKr + "objectActedOn', '" + first->fronts[f] + "')"), 2u)
        << first->fronts[f];
  }
  // A map moved by 5 m (beyond the kitchen) matches nothing: new individuals.
  SemanticMap moved = *map_;
  for (auto& c : moved.cabinets) c.T_world_box.translation().x() += 5.0;
  for (auto& f : moved.fronts) f.T_world_front.translation().x() += 5.0;
  for (auto& h : moved.handles) h.position.x() += 5.0;
  for (auto& p : moved.planes) p.T_world_plane.translation().x() += 5.0;
  for (auto& o : moved.objects) o.T_world_box.translation().x() += 5.0;
  auto third = RecordSemanticMap(*kb, moved, map_iri, 300.0, Named("test"));
  ASSERT_TRUE(third.ok()) << third.status();
  EXPECT_EQ(Count(*kb, "rdfs_individual_of(X, knowrob:'Drawer')"), 2 * drawers);
}

// The objects on the counter and the table: their KnowRob classes, standing
// on_Physical of the support they were found on, and perceived again (not
// duplicated) when the same kitchen is recorded a second time.
TEST_F(InterpretKbTest, ObjectsOnSupportsStandOnThemAndAreReperceived) {
  ASSERT_TRUE(map_);
  const SemanticMap& m = *map_;
  ASSERT_GE(m.objects.size(), 2u) << "the small kitchen has items on its counter and table";
  const std::string map_iri = kKr + "SemanticEnvironmentMap_test";
  auto kb = KbWithMap(map_iri);
  auto first = RecordSemanticMap(*kb, m, map_iri, 100.0, Named("test"));
  ASSERT_TRUE(first.ok()) << first.status();
  ASSERT_EQ(first->surface_objects.size(), m.objects.size());
  ASSERT_EQ(first->surface_object_supports.size(), m.objects.size());
  std::map<std::string, std::size_t> per_class;
  for (const auto& o : m.objects) ++per_class[SurfaceObjectClassName(o.klass)];
  for (const auto& [klass, n] : per_class)
    EXPECT_EQ(Count(*kb, "rdfs_individual_of(X, '" + kKr + klass + "')"), n) << klass;
  std::size_t on = 0;
  for (std::size_t i = 0; i < m.objects.size(); ++i) {
    ASSERT_FALSE(first->surface_object_supports[i].empty()) << "object " << i << " has no support";
    on += Count(*kb, "on_Physical('" + first->surface_objects[i] + "', '" +
                         first->surface_object_supports[i] + "')");
    EXPECT_EQ(Count(*kb, "rdf_has('" + first->surface_objects[i] + "', '" + kKr +
                             "describedInMap', '" + map_iri + "')"),
              1u);
  }
  EXPECT_EQ(on, m.objects.size());
  auto second = RecordSemanticMap(*kb, m, map_iri, 200.0, Named("test"));
  ASSERT_TRUE(second.ok()) << second.status();
  EXPECT_EQ(second->surface_objects, first->surface_objects);
  EXPECT_EQ(second->created, 0u);
  for (const auto& [klass, n] : per_class)
    EXPECT_EQ(Count(*kb, "rdfs_individual_of(X, '" + kKr + klass + "')"), n) << klass;
  for (const std::string& o : first->surface_objects)
    EXPECT_EQ(Count(*kb, "rdf_has(P, '" + kKr + "objectActedOn', '" + o + "')"), 2u) << o;
}

TEST(InterpretKbArgs, RefusesAnEmptyMapAndATimeThatIsNotFinite) {
  auto kb = reason::KnowledgeBase::OpenMemory();
  ASSERT_TRUE(kb.ok());
  SemanticMap m;
  EXPECT_EQ(RecordSemanticMap(**kb, m, "", 1.0).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(RecordSemanticMap(**kb, m, kKr + "M", std::nan("")).status().code(),
            StatusCode::kInvalidArgument);
}

#ifdef SOMKB_CLI_BINARY
int RunSomkb(const std::string& args) {
  const std::string cmd = std::string(SOMKB_CLI_BINARY) + " " + args + " >/dev/null 2>&1";
  return std::system(cmd.c_str());
}

// `somkb import` asserts the map; export + load into a fresh KB keeps every triple.
TEST(InterpretKbCli, ImportAssertsTheMapAndExportLoadKeepsItsTriples) {
  test_support::TempDir dir("interpret_kb_cli");
  sim::SimulatorOptions so = test_support::SmallSimOptions(dir.path() / "cap", 320, 8, 3, 0);
  ASSERT_TRUE(sim::SimulateCapture(so).ok());
  const fs::path kb = dir.path() / "kb.db", kb2 = dir.path() / "kb2.db";
  const fs::path out = dir.path() / "out";
  ASSERT_EQ(RunSomkb("--kb " + kb.string() + " import " + so.out + " --out " + out.string()), 0);
  {
    std::ifstream in(out / "import.json");
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_NE(text.find("\"kb_map\""), std::string::npos) << text;
  }
  const fs::path a = dir.path() / "a.ttl", s = dir.path() / "s.ttl";
  ASSERT_EQ(RunSomkb("--kb " + kb.string() + " export --graph A " + a.string()), 0);
  ASSERT_EQ(RunSomkb("--kb " + kb.string() + " export --graph S " + s.string()), 0);
  ASSERT_EQ(RunSomkb("--kb " + kb2.string() + " load --graph A " + a.string()), 0);
  ASSERT_EQ(RunSomkb("--kb " + kb2.string() + " load --graph S " + s.string()), 0);
  const std::string fronts =
      "(rdfs_individual_of(X, '" + kKr + "Drawer') ; rdfs_individual_of(X, '" + kKr + "Door'))";
  std::size_t first_fronts = 0;
  {
    auto k1 = reason::KnowledgeBase::Open(kb);
    ASSERT_TRUE(k1.ok()) << k1.status();
    auto k2 = reason::KnowledgeBase::Open(kb2);
    ASSERT_TRUE(k2.ok()) << k2.status();
    first_fronts = Count(**k1, fronts);
    EXPECT_GT(first_fronts, 0u);
    EXPECT_EQ((*k1)->Stats().store.per_graph, (*k2)->Stats().store.per_graph);
    EXPECT_EQ(Count(**k2, fronts), first_fronts);
  }
  // The same capture imported again: the same fronts, each perceived twice.
  ASSERT_EQ(RunSomkb("--kb " + kb.string() + " import " + so.out + " --out " +
                     (dir.path() / "out2").string()),
            0);
  auto k1 = reason::KnowledgeBase::Open(kb);
  ASSERT_TRUE(k1.ok()) << k1.status();
  EXPECT_EQ(Count(**k1, fronts), first_fronts);
  EXPECT_EQ(Count(**k1, fronts + ", rdf_has(P, '" + kKr + "objectActedOn', X)"), 2 * first_fronts);
}
#endif

}  // namespace
}  // namespace somkb::mapping
