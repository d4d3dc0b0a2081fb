// SPDX-License-Identifier: BSD-3-Clause
//
// The kitchen generator: data/kitchen.ttl is exactly what --demo writes; the
// demo has KnowRob's semantic-map structure and uses only T-box terms; generated
// KBs are deterministic for a seed and have the counts their knobs ask for.
#include "kitchen_gen/kitchen_gen.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>

#include "ontology/rdf_graph.h"

namespace somkb::ontology_test {
namespace {

namespace kg = somkb::kitchen_gen;

constexpr const char* kT = "http://somkb.org/graph/T";
constexpr const char* kA = "http://somkb.org/graph/A";

std::string ReadFile(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string Demo(kg::Format f = kg::Format::kTurtle) {
  std::ostringstream out;
  auto stats = kg::WriteDemoKitchen(out, f);
  EXPECT_TRUE(stats.ok()) << stats.status();
  return out.str();
}

std::string Generate(const kg::GeneratorOptions& o, kg::KitchenStats* stats = nullptr) {
  std::ostringstream out;
  auto s = kg::WriteGeneratedKitchen(o, out);
  EXPECT_TRUE(s.ok()) << s.status();
  if (stats && s.ok()) *stats = *s;
  return out.str();
}

double Float(const RdfGraphs& g, const std::string& s, const std::string& p) {
  const auto v = g.Objects(s, Kr(p));
  EXPECT_EQ(v.size(), 1u) << s << " " << p;
  return v.empty() || !v[0].AsDouble() ? NAN : *v[0].AsDouble();
}

int64_t TimeOf(const RdfGraphs& g, const std::string& perception) {
  const auto t = g.ObjectIris(perception, Kr("startTime"));
  EXPECT_EQ(t.size(), 1u) << perception;
  if (t.empty()) return -1;
  const std::string name = t.begin()->substr(Kr("timepoint_").size());
  return std::stoll(name);
}

TEST(KitchenGenTest, CommittedDemoIsWhatTheGeneratorWrites) {
  const auto committed = SourcePath("data/kitchen.ttl");
  ASSERT_TRUE(std::filesystem::exists(committed));
  EXPECT_TRUE(Demo() == ReadFile(committed))
      << "data/kitchen.ttl is stale: run somkb_gen_kitchen --demo -o data/kitchen.ttl";
  EXPECT_LT(std::filesystem::file_size(committed), 1u << 20);
}

TEST(KitchenGenTest, TurtleAndNTriplesHoldTheSameTriples) {
  RdfGraphs g;
  const auto ttl = g.LoadText(Demo(kg::Format::kTurtle), "demo.ttl", "urn:ttl");
  const auto nt =
      g.LoadText(Demo(kg::Format::kNTriples), "demo.nt", "urn:nt", store::RdfFormat::kNTriples);
  std::ostringstream sink;
  const auto stats = kg::WriteDemoKitchen(sink);
  ASSERT_TRUE(stats.ok());
  EXPECT_EQ(ttl.triples_read, static_cast<uint64_t>(stats->triples));
  EXPECT_EQ(nt.triples_read, ttl.triples_read);
  EXPECT_TRUE(ttl.skipped.empty());
  // Same triples: every quad of one graph has its twin in the other.
  const auto& snap = g.snapshot();
  const auto ttl_g = *snap.LookupIri("urn:ttl"), nt_g = *snap.LookupIri("urn:nt");
  uint64_t missing = 0;
  snap.Scan({.g = ttl_g}, [&](const store::Quad& q) {
    if (!snap.Contains({q.s, q.p, q.o, nt_g})) ++missing;
    return true;
  });
  EXPECT_EQ(missing, 0u);
}

class DemoKitchenTest : public ::testing::Test {
 protected:
  void SetUp() override {
    g_.Load(SourcePath("ontology/knowrob_somkb.ttl"), kT);
    g_.Load(SourcePath("data/kitchen.ttl"), kA);
  }
  std::set<std::string> Individuals(const std::string& cls) const {
    return g_.Subjects(kRdfType, Kr(cls), kA);
  }
  RdfGraphs g_;
};

TEST_F(DemoKitchenTest, UsesOnlyTboxClassesAndProperties) {
  const auto classes = g_.Subjects(kRdfType, kOwlClass, kT);
  std::set<std::string> props;
  for (const char* t : {"ObjectProperty", "DatatypeProperty"}) {
    for (const auto& p : g_.Subjects(kRdfType, std::string(kOwl) + t, kT)) props.insert(p);
  }
  const auto& snap = g_.snapshot();
  const auto type_id = *snap.LookupIri(kRdfType);
  uint64_t checked = 0;
  snap.Scan({.g = *snap.LookupIri(kA)}, [&](const store::Quad& q) {
    const std::string p(snap.Get(q.p).value);
    if (q.p == type_id) {
      const std::string o(snap.Get(q.o).value);
      if (o != std::string(kOwl) + "NamedIndividual") {
        EXPECT_TRUE(classes.count(o)) << "undefined class " << o;
      }
    } else if (p.rfind(kKr, 0) == 0) {
      EXPECT_TRUE(props.count(p)) << "undefined property " << p;
    }
    ++checked;
    return true;
  });
  EXPECT_GT(checked, 2000u);
}

TEST_F(DemoKitchenTest, HasThePaperQueryObjects) {
  EXPECT_TRUE(g_.Has(Kr("Cup67"), kRdfType, Kr("Cup")));
  EXPECT_TRUE(g_.Has(Kr("Cupboard1"), Kr("properPhysicalParts"), Kr("Door1")));
  EXPECT_TRUE(g_.Has(Kr("Door1"), Kr("hingedTo"), Kr("Cupboard1")));
  EXPECT_TRUE(g_.Has(Kr("Door1"), Kr("properPhysicalParts"), Kr("Handle1")));
  const auto traj = g_.ObjectIris(Kr("Cupboard1"), Kr("openingTrajectory"));
  ASSERT_EQ(traj.size(), 1u);
  EXPECT_EQ(g_.ObjectIris(*traj.begin(), Kr("pointOnTrajectory")).size(), 7u);
  // The first point is the handle, the last is the handle swung open by 90 deg.
  EXPECT_NEAR(Float(g_, Kr("OpeningTrajectory_Cupboard1_P0"), "yCoord"), 0.55, 1e-6);
  EXPECT_NEAR(Float(g_, Kr("OpeningTrajectory_Cupboard1_P6"), "xCoord"), 1.15, 1e-6);
  EXPECT_NEAR(Float(g_, Kr("OpeningTrajectory_Cupboard1_P6"), "yCoord"), -0.04, 1e-6);
  // Cup67's newest pose is inside Cupboard1's box.
  const auto latest = g_.ObjectIris(Kr("Cup67"), Kr("latestDetectionOfObject"));
  ASSERT_EQ(latest.size(), 1u);
  const auto mat = *g_.ObjectIris(*latest.begin(), Kr("eventOccursAt")).begin();
  EXPECT_NEAR(Float(g_, mat, "m03"), 0.30, 1e-6);
  EXPECT_NEAR(Float(g_, mat, "m23"), 0.10, 1e-6);
  EXPECT_EQ(TimeOf(g_, *latest.begin()), 1700000600);
}

TEST_F(DemoKitchenTest, ArticulationFollowsKnowrobsJointModel) {
  EXPECT_EQ(Individuals("HingedJoint").size(), 5u);
  EXPECT_EQ(Individuals("PrismaticJoint").size(), 4u);
  for (const char* kind : {"HingedJoint", "PrismaticJoint"}) {
    for (const auto& j : Individuals(kind)) {
      EXPECT_EQ(g_.ObjectIris(j, Kr("connectedTo-Rigidly")).size(), 2u) << j;
      EXPECT_LE(Float(g_, j, "minJointValue"), Float(g_, j, "maxJointValue")) << j;
      const auto dir = g_.ObjectIris(j, Kr("direction"));
      ASSERT_EQ(dir.size(), 1u) << j;
      const double x = Float(g_, *dir.begin(), "vectorX"), y = Float(g_, *dir.begin(), "vectorY"),
                   z = Float(g_, *dir.begin(), "vectorZ");
      EXPECT_NEAR(x * x + y * y + z * z, 1.0, 1e-6) << j;
      EXPECT_EQ(g_.Subjects(Kr("properPhysicalParts"), j).size(), 1u) << j << " is nobody's part";
    }
  }
  // Drawers open by pulling; doors swing.
  for (const auto& d : Individuals("Drawer")) {
    EXPECT_EQ(g_.ObjectIris(d, Kr("prismaticallyConnectedTo")),
              std::set<std::string>{Kr("Cabinet1")})
        << d;
  }
  for (const auto& d : Individuals("Door")) {
    const auto body = g_.ObjectIris(d, Kr("hingedTo"));
    ASSERT_EQ(body.size(), 1u) << d;
    EXPECT_TRUE(g_.Has(*body.begin(), Kr("properPhysicalParts"), d)) << d;
  }
  // Every handle belongs to a door, drawer or rack.
  for (const auto& h : Individuals("Handle")) {
    const auto owner = g_.Subjects(Kr("properPhysicalParts"), h);
    ASSERT_EQ(owner.size(), 1u) << h;
    const std::string o = *owner.begin();
    EXPECT_TRUE(g_.Has(o, kRdfType, Kr("Door")) || g_.Has(o, kRdfType, Kr("Drawer")) ||
                g_.Has(o, kRdfType, Kr("RackOfDishwasher")))
        << h << " belongs to " << o;
  }
  EXPECT_EQ(Individuals("Handle").size(), 9u);
}

TEST_F(DemoKitchenTest, PerceptionsAreReifiedAndChained) {
  const auto perceptions = Individuals("SemanticMapPerception");
  EXPECT_EQ(perceptions.size(), 62u);
  std::map<std::string, int> per_object;
  for (const auto& p : perceptions) {
    const auto obj = g_.ObjectIris(p, Kr("objectActedOn"));
    ASSERT_EQ(obj.size(), 1u) << p;
    ++per_object[*obj.begin()];
    const auto mat = g_.ObjectIris(p, Kr("eventOccursAt"));
    ASSERT_EQ(mat.size(), 1u) << p;
    EXPECT_TRUE(g_.Has(*mat.begin(), kRdfType, Kr("RotationMatrix3D")));
    for (int r = 0; r < 4; ++r) {
      for (int c = 0; c < 4; ++c) {
        const double v = Float(g_, *mat.begin(), "m" + std::to_string(r) + std::to_string(c));
        if (r == 3) {
          EXPECT_EQ(v, c == 3 ? 1.0 : 0.0) << *mat.begin();
        }
      }
    }
    const auto tp = g_.ObjectIris(p, Kr("startTime"));
    ASSERT_EQ(tp.size(), 1u);
    EXPECT_TRUE(g_.Has(*tp.begin(), kRdfType, Kr("TimePoint")));
    // previousDetectionOfObject points to an earlier perception of the same object.
    for (const auto& prev : g_.ObjectIris(p, Kr("previousDetectionOfObject"))) {
      EXPECT_EQ(g_.ObjectIris(prev, Kr("objectActedOn")), obj);
      EXPECT_LT(TimeOf(g_, prev), TimeOf(g_, p));
    }
  }
  EXPECT_EQ(per_object.size(), 55u);
  EXPECT_EQ(per_object[Kr("Mug1")], 3);
  EXPECT_EQ(per_object[Kr("Cup67")], 2);
  EXPECT_EQ(per_object[Kr("Cupboard1")], 1);
  // latestDetectionOfObject is the newest one.
  for (const auto& [obj, n] : per_object) {
    const auto latest = g_.ObjectIris(obj, Kr("latestDetectionOfObject"));
    ASSERT_EQ(latest.size(), 1u) << obj;
    EXPECT_TRUE(g_.ObjectIris(*latest.begin(), Kr("previousDetectionOfObject")).size() ==
                (n > 1 ? 1u : 0u));
    for (const auto& p : g_.Subjects(Kr("objectActedOn"), obj)) {
      EXPECT_LE(TimeOf(g_, p), TimeOf(g_, *latest.begin()));
    }
  }
}

TEST_F(DemoKitchenTest, FridgeDoorWidthIsUnitTyped) {
  const auto w = g_.Objects(Kr("FridgeDoor1"), Kr("widthOfObject"));
  ASSERT_EQ(w.size(), 1u);
  EXPECT_EQ(w[0].value, "60.0");
  EXPECT_EQ(w[0].datatype, "http://qudt.org/vocab/unit#Centimeter");
  const auto d = g_.Objects(Kr("Cupboard1"), Kr("depthOfObject"));
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].datatype, std::string(kXsd) + "float");
}

TEST_F(DemoKitchenTest, EveryPhysicalObjectIsInTheMapWithALabel) {
  const auto in_map = g_.Subjects(Kr("describedInMap"), Kr("DemoKitchenMap"));
  EXPECT_EQ(in_map.size(), 56u);  // 55 perceived objects and the Kitchen1 place
  for (const auto& o : in_map) EXPECT_EQ(g_.Objects(o, kLabel).size(), 1u) << o;
}

TEST(GeneratedKitchenTest, IsDeterministicForASeed) {
  kg::GeneratorOptions o;
  o.num_objects = 150;
  o.perceptions_per_object = 4;
  o.seed = 42;
  const std::string a = Generate(o), b = Generate(o);
  EXPECT_TRUE(a == b);
  o.seed = 43;
  EXPECT_FALSE(a == Generate(o)) << "the seed has no effect";
}

TEST(GeneratedKitchenTest, HasTheCountsItsKnobsAskFor) {
  const struct {
    int64_t objects;
    int perceptions;
  } cases[] = {{1, 1}, {5, 2}, {55, 1}, {100, 10}, {1000, 3}};
  for (const auto& c : cases) {
    kg::GeneratorOptions o;
    o.num_objects = c.objects;
    o.perceptions_per_object = c.perceptions;
    o.format = kg::Format::kNTriples;
    kg::KitchenStats stats;
    const std::string text = Generate(o, &stats);
    RdfGraphs g;
    const auto report = g.LoadText(text, "generated.nt", kA, store::RdfFormat::kNTriples);
    EXPECT_EQ(report.triples_read, static_cast<uint64_t>(stats.triples));
    EXPECT_EQ(stats.objects, c.objects);
    EXPECT_EQ(g.Count(Kr("latestDetectionOfObject")), static_cast<uint64_t>(c.objects))
        << c.objects;
    EXPECT_EQ(g.Count(kRdfType, Kr("SemanticMapPerception")),
              static_cast<uint64_t>(c.objects * c.perceptions));
    EXPECT_EQ(g.Count(Kr("objectActedOn")), static_cast<uint64_t>(c.objects * c.perceptions));
    EXPECT_EQ(g.Count(Kr("previousDetectionOfObject")),
              static_cast<uint64_t>(c.objects * (c.perceptions - 1)));
    EXPECT_EQ(g.Count(kRdfType, Kr("TimePoint")), static_cast<uint64_t>(c.perceptions));
    EXPECT_EQ(stats.modules, (c.objects + 54) / 55);
  }
}

TEST(GeneratedKitchenTest, Cup67EndsInCupboard1AtEverySize) {
  for (int64_t n : {5, 100, 1000}) {
    kg::GeneratorOptions o;
    o.num_objects = n;
    o.perceptions_per_object = 6;
    o.seed = static_cast<uint64_t>(n);
    RdfGraphs g;
    g.LoadText(Generate(o), "generated.ttl", kA);
    const auto latest = g.ObjectIris(Kr("Cup67"), Kr("latestDetectionOfObject"));
    ASSERT_EQ(latest.size(), 1u);
    EXPECT_EQ(TimeOf(g, *latest.begin()), o.start_time + 5 * o.time_step);
    const auto mat = *g.ObjectIris(*latest.begin(), Kr("eventOccursAt")).begin();
    // Cupboard1 spans x 0..0.6, y 0..0.6, z 0..0.86.
    EXPECT_NEAR(Float(g, mat, "m03"), 0.30, 1e-6);
    EXPECT_NEAR(Float(g, mat, "m13"), 0.20, 1e-6);
    EXPECT_NEAR(Float(g, mat, "m23"), 0.10, 1e-6);
    EXPECT_EQ(g.ObjectIris(Kr("Cupboard1"), Kr("openingTrajectory")).size(), 1u);
  }
}

TEST(GeneratedKitchenTest, LaterModulesAreRenamedAndMoved) {
  kg::GeneratorOptions o;
  o.num_objects = 120;
  o.perceptions_per_object = 1;
  RdfGraphs g;
  g.LoadText(Generate(o), "generated.ttl", kA);
  EXPECT_TRUE(g.Has(Kr("Door1_1"), Kr("hingedTo"), Kr("Cupboard1_1")));
  EXPECT_TRUE(g.Has(Kr("Door1_2"), Kr("hingedTo"), Kr("Cupboard1_2")));
  const auto m0 =
      *g.ObjectIris(Kr("SemanticMapPerception_Cupboard1_0"), Kr("eventOccursAt")).begin();
  const auto m1 =
      *g.ObjectIris(Kr("SemanticMapPerception_Cupboard1_1_0"), Kr("eventOccursAt")).begin();
  EXPECT_NEAR(Float(g, m1, "m03") - Float(g, m0, "m03"), 7.0, 1e-6);
  EXPECT_NEAR(Float(g, m1, "m13") - Float(g, m0, "m13"), 0.0, 1e-6);
  // The last module is cut: 120 = 2 * 55 + 10 objects.
  EXPECT_TRUE(g.ObjectIris(Kr("Cupboard1_2"), Kr("latestDetectionOfObject")).size() == 1);
  EXPECT_TRUE(g.ObjectIris(Kr("Refrigerator1_2"), kRdfType).empty());
}

TEST(GeneratedKitchenTest, RejectsBadKnobsNamingTheField) {
  std::ostringstream out;
  kg::GeneratorOptions o;
  o.num_objects = 0;
  auto r = kg::WriteGeneratedKitchen(o, out);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(r.status().message().find("num_objects"), std::string::npos);
  o.num_objects = 10;
  o.perceptions_per_object = 0;
  r = kg::WriteGeneratedKitchen(o, out);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("perceptions_per_object"), std::string::npos);
  EXPECT_TRUE(out.str().empty()) << "nothing is written for bad knobs";
}

TEST(GeneratedKitchenTest, UnwritablePathIsAnIoErrorNamingIt) {
  const auto path = std::filesystem::temp_directory_path() / "somkb-no-such-dir" / "x" / "kb.ttl";
  const auto r = kg::WriteDemoKitchenFile(path);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kIOError);
  EXPECT_NE(r.status().message().find(path.string()), std::string::npos);
}

TEST(GeneratedKitchenTest, WritesFiles) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("somkb-kitchen-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  kg::GeneratorOptions o;
  o.num_objects = 60;
  o.perceptions_per_object = 2;
  const auto r = kg::WriteGeneratedKitchenFile(o, dir / "kb.ttl");
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(ReadFile(dir / "kb.ttl"), Generate(o));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace somkb::ontology_test
