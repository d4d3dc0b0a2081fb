// SPDX-License-Identifier: BSD-3-Clause
//
// The SWI semweb predicates of kb/semweb.pl and semweb_builtins.cc against
// SWI-Prolog's documented behaviour, on knowrob.owl and the ias kitchen map
// (rdf_load/2 of the published files, as KnowRob's owl_parse does).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "somkb/reason/knowledge_base.h"

namespace somkb::reason {
namespace {

namespace fs = std::filesystem;

fs::path Shared(const std::string& name) {
  return fs::path(SOMKB_SHARED_DIR) / "data" / "knowrob" / name;
}

class SemwebTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::exists(Shared("ias_semantic_map.owl")))
      GTEST_SKIP() << "../shared/data/knowrob absent: " << Shared("ias_semantic_map.owl");
    auto kb = KnowledgeBase::OpenMemory();
    ASSERT_TRUE(kb.ok()) << kb.status();
    kb_ = std::move(kb).value();
    ASSERT_EQ(First("rdf_load('" + Shared("knowrob.owl").string() + "', [blank_nodes(noshare)]), " +
                        "rdf_load('" + Shared("ias_semantic_map.owl").string() + "'), " +
                        "rdf_load('" + Shared("ias_semantic_map.owl").string() + "'), X = ok",
                    "X"),
              "ok");
  }
  // Value of var in the first solution; "false" / "error: ..." otherwise.
  std::string First(const std::string& goal, const std::string& var) {
    AskOptions o;
    o.limit = 1;
    auto sols = kb_->AskAll(goal, o);
    if (!sols.ok()) return "error: " + sols.status().message();
    if (sols->empty()) return "false";
    for (const auto& b : (*sols)[0].bindings)
      if (b.name == var)
        return b.value.kind == Value::Kind::kAtom ? b.value.text : b.value.ToText();
    return "unbound";
  }
  size_t Count(const std::string& goal) {
    auto sols = kb_->AskAll(goal);
    EXPECT_TRUE(sols.ok()) << goal << ": " << sols.status();
    return sols.ok() ? sols->size() : 0;
  }
  std::unique_ptr<KnowledgeBase> kb_;
};

TEST_F(SemwebTest, LoadIsOncePerFileIntoTheFilesGraph) {
  std::string g = "file://" + fs::weakly_canonical(Shared("ias_semantic_map.owl")).string();
  EXPECT_EQ(First("rdf_graph(G), G == '" + g + "', X = yes", "X"), "yes");
  // 2600 distinct triples in the map's graph, once although loaded twice.
  EXPECT_EQ(Count("rdf(_, _, _, '" + g + "')"), 2600u);
  EXPECT_EQ(First("rdf_statistics(triples(N)), (N > 6000 -> X = many ; X = few)", "X"), "many");
  EXPECT_EQ(First("catch(rdf_load('/no/such/file.owl'), error(E, _), true)", "E"),
            "existence_error(source_sink, '/no/such/file.owl')");
}

TEST_F(SemwebTest, PrefixesAndIris) {
  EXPECT_EQ(First("rdf_register_ns(ias, 'http://knowrob.org/kb/ias_semantic_map.owl#', "
                  "[keep(true)]), rdf_global_id(ias:closet0, X)",
                  "X"),
            "http://knowrob.org/kb/ias_semantic_map.owl#closet0");
  EXPECT_EQ(First("rdf_equal(knowrob:'Cup', X)", "X"), "http://knowrob.org/kb/knowrob.owl#Cup");
  EXPECT_EQ(First("rdf_equal(knowrob:'Cup', 'http://knowrob.org/kb/knowrob.owl#Cup'), X = y", "X"),
            "y");
  // rdf_split_url: the namespace ends with the last # (or /).
  EXPECT_EQ(First("rdf_split_url(P, L, 'http://knowrob.org/kb/knowrob.owl#Cup'), X = P-L", "X"),
            "'http://knowrob.org/kb/knowrob.owl#'-'Cup'");
  EXPECT_EQ(First("rdf_split_url(P, L, 'http://qudt.org/vocab/unit/meter'), X = P-L", "X"),
            "'http://qudt.org/vocab/unit/'-meter");
  EXPECT_EQ(First("rdf_split_url('http://a.org/ns#', x, U)", "U"), "http://a.org/ns#x");
  EXPECT_EQ(First("concat_atom([a, b, c], '-', X)", "X"), "a-b-c");
  EXPECT_EQ(First("concat_atom(L, '-', 'a-b')", "L"), "[a, b]");
}

TEST_F(SemwebTest, SchemaPredicatesOnKnowrobOwl) {
  // rdfs_subproperty_of is reflexive and transitive.
  EXPECT_EQ(First("rdfs_subproperty_of(knowrob:properPhysicalParts, X), "
                  "X == 'http://knowrob.org/kb/knowrob.owl#properPhysicalParts', Y = y",
                  "Y"),
            "y");
  EXPECT_EQ(
      First("rdfs_subproperty_of(knowrob:properPhysicalParts, knowrob:physicalParts), X = y", "X"),
      "y");
  EXPECT_EQ(First("owl_direct_subclass_of(knowrob:'Cup', X)", "X"),
            "http://knowrob.org/kb/knowrob.owl#DrinkingVessel");
  EXPECT_EQ(First("rdfs_instance_of('http://knowrob.org/kb/ias_semantic_map.owl#closet0', X), X == "
                  "'http://knowrob.org/kb/knowrob.owl#Cupboard', Y = y",
                  "Y"),
            First("rdfs_individual_of('http://knowrob.org/kb/ias_semantic_map.owl#closet0', X), X "
                  "== 'http://knowrob.org/kb/knowrob.owl#Cupboard', Y = y",
                  "Y"));
  EXPECT_EQ(First("rdf_has('http://knowrob.org/kb/ias_semantic_map.owl#closet0', "
                  "knowrob:physicalParts, _, P)",
                  "P"),
            "http://knowrob.org/kb/knowrob.owl#properPhysicalParts");
  EXPECT_EQ(
      First("rdf_reachable(knowrob:'Cup', rdfs:subClassOf, knowrob:'SpatialThing'), X = y", "X"),
      "y");
  EXPECT_EQ(First("rdf_reachable(knowrob:'Cup', rdfs:subClassOf, knowrob:'Cup'), X = y", "X"), "y");
  EXPECT_EQ(First("rdf_subject(knowrob:'Cup'), X = y", "X"), "y");
  EXPECT_EQ(First("rdf_current_predicate(knowrob:properPhysicalParts), X = y", "X"), "y");
  EXPECT_EQ(First("rdf_current_predicate(knowrob:noSuchProperty), X = y", "X"), "false");
  // SWI's rdfs_label/2 gives the label's text, whatever its language.
  EXPECT_EQ(First("rdfs_label(knowrob:'Cup', L)", "L"), "cup");
  EXPECT_EQ(First("rdf_generation(G0), rdf_assert('http://ex.org/a', 'http://ex.org/b', "
                  "'http://ex.org/c'), rdf_generation(G1), (G1 > G0 -> X = changed ; X = same)",
                  "X"),
            "changed");
}

}  // namespace
}  // namespace somkb::reason
