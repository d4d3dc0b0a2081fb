// SPDX-License-Identifier: BSD-3-Clause
//
// The SWI semweb predicates of kb/semweb.pl and semweb_builtins.cc against
// SWI-Prolog's documented behaviour, on knowrob.owl and the ias kitchen map
// (rdf_load/2 of the published files, as KnowRob's owl_parse does).
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>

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

// rdf_update/4,5 (SWI's actions) and the RDF/XML pieces that KnowRob's
// export_to_owl/2 writes on an open stream; the written file reads back.
TEST_F(SemwebTest, UpdateAndSaveSubjectsInPieces) {
  const std::string rm = "'http://knowrob.org/kb/ias_semantic_map.owl#rotationmatrix3d_98'";
  const std::string m00 = "'http://knowrob.org/kb/knowrob.owl#m00'";
  const std::string before = First("rdf(" + rm + ", " + m00 + ", O)", "O");
  ASSERT_NE(before, "false");
  EXPECT_EQ(First("rdf_update(" + rm + ", " + m00 +
                      ", _, object(literal(type(xsd:double, '0.5')))), "
                      "findall(O, rdf(" +
                      rm + ", " + m00 + ", O), Os)",
                  "Os"),
            "[literal(type('http://www.w3.org/2001/XMLSchema#double', '0.5'))]");
  EXPECT_EQ(First("rdf_update(" + rm + ", " + m00 +
                      ", _, predicate(knowrob:m00b)), "
                      "(rdf(" +
                      rm + ", " + m00 + ", _) -> R = old ; rdf(" + rm +
                      ", knowrob:m00b, _) -> R = moved ; R = lost)",
                  "R"),
            "moved");
  EXPECT_EQ(First("rdf_update(" + rm +
                      ", knowrob:m00b, _, graph(scratch)), "
                      "rdf(" +
                      rm + ", knowrob:m00b, _, G)",
                  "G"),
            "scratch");
  EXPECT_EQ(
      First("catch(rdf_update(" + rm + ", knowrob:m00b, _, colour(red)), error(E, _), true)", "E"),
      "domain_error(rdf_action, colour(red))");
  const fs::path out =
      fs::temp_directory_path() / ("somkb_pieces_" + std::to_string(getpid()) + ".owl");
  EXPECT_EQ(First("open('" + out.string() +
                      "', write, S, [encoding(ascii)]), "
                      "rdf_save_header(S, [write_xml_base(true)]), "
                      "forall(member(A, [" +
                      rm +
                      ", knowrob:'Cupboard']), rdf_save_subject(S, A, _)), "
                      "rdf_save_footer(S), close(S), X = ok",
                  "X"),
            "ok");
  auto fresh = KnowledgeBase::OpenMemory();
  ASSERT_TRUE(fresh.ok());
  auto sols = (*fresh)->AskAll("rdf_load('" + out.string() + "'), findall(P-O, rdf(" + rm +
                               ", P, O), L), length(L, N)");
  ASSERT_TRUE(sols.ok()) << sols.status();
  ASSERT_EQ(sols->size(), 1u);
  const std::string n_back = (*sols)[0].bindings.back().value.ToText();
  EXPECT_EQ(n_back, First("findall(P-O, rdf(" + rm + ", P, O), L), length(L, N)", "N"));
  EXPECT_NE(n_back, "0");
  fs::remove(out);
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

// Small fixtures in a temp dir: rdf_load's imports(true), rdf_save/1,2, the
// literal forms SWI gives typed and plain strings, and file access refused.
class SemwebFilesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("somkb_semweb_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "pkgs" / "lib_pkg" / "owl");
    auto kb = KnowledgeBase::OpenMemory();
    ASSERT_TRUE(kb.ok()) << kb.status();
    kb_ = std::move(kb).value();
  }
  void TearDown() override { fs::remove_all(dir_); }
  void Write(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }
  std::string First(const std::string& goal, const std::string& var, AskOptions o = {}) {
    o.limit = 1;
    auto sols = kb_->AskAll(goal, o);
    if (!sols.ok()) return "error: " + sols.status().message();
    if (sols->empty()) return "false";
    for (const auto& b : (*sols)[0].bindings)
      if (b.name == var) return b.value.ToText();
    return "unbound";
  }
  fs::path dir_;
  std::unique_ptr<KnowledgeBase> kb_;
};

const char* kTtlHead =
    "@prefix owl: <http://www.w3.org/2002/07/owl#> .\n"
    "@prefix xsd: <http://www.w3.org/2001/XMLSchema#> .\n@prefix e: <http://e.org/> .\n";

TEST_F(SemwebFilesTest, LoadFollowsImportsOnRequestAndNamesTheMissingOnes) {
  Write(dir_ / "map.ttl", std::string(kTtlHead) +
                              "<http://e.org/map> owl:imports <package://lib_pkg/owl/lib.ttl>, "
                              "<package://gone_pkg/owl/x.owl> .\n");
  Write(dir_ / "pkgs" / "lib_pkg" / "owl" / "lib.ttl",
        std::string(kTtlHead) +
            "<http://e.org/lib> owl:imports <../../../map.ttl> .\n"
            "e:Cup e:label \"lib\" .\n");
  const std::string map = (dir_ / "map.ttl").string();
  // Without imports(true) only the file itself.
  EXPECT_EQ(
      First("rdf_load('" + map + "'), (rdf('http://e.org/Cup', _, _) -> X = yes ; X = no)", "X"),
      "no");
  EXPECT_EQ(First("rdf_load('" + map + "', [imports(true), owl_path(['" + (dir_ / "pkgs").string() +
                      "']), missing(M)])",
                  "M"),
            "['package://gone_pkg/owl/x.owl']");
  EXPECT_EQ(First("rdf('http://e.org/Cup', 'http://e.org/label', L)", "L"), "literal(lib)");
  // Each file went into its own graph, once (the import back to map.ttl included).
  EXPECT_EQ(
      First("findall(G, (rdf_graph(G), sub_atom(G, 0, _, _, 'file://')), Gs), length(Gs, N)", "N"),
      "2");
}

TEST_F(SemwebFilesTest, TypedStringsReadAsSwiGivesThemAndSaveRoundTrips) {
  Write(dir_ / "s.ttl", std::string(kTtlHead) +
                            "e:Counter e:label \"Counter\"^^xsd:string ; e:note \"plain\" ;\n"
                            "    e:width \"0.5\"^^xsd:float ; e:name \"Theke\"@de .\n");
  ASSERT_EQ(First("rdf_load('" + (dir_ / "s.ttl").string() + "'), X = ok", "X"), "ok");
  EXPECT_EQ(First("rdf('http://e.org/Counter', 'http://e.org/label', L)", "L"),
            "literal(type('http://www.w3.org/2001/XMLSchema#string', 'Counter'))");
  EXPECT_EQ(First("rdf('http://e.org/Counter', 'http://e.org/note', L)", "L"), "literal(plain)");
  // Bound patterns match either form: literal(V) a typed string, type(T, V) a plain one.
  EXPECT_EQ(
      First(
          "rdf('http://e.org/Counter', 'http://e.org/label', literal('Counter')) -> X = y ; X = n",
          "X"),
      "y");
  EXPECT_EQ(First("rdf('http://e.org/Counter', 'http://e.org/note', literal(type(T, plain)))", "T"),
            "'http://www.w3.org/2001/XMLSchema#string'");
  // rdf_assert keeps literal(type(xsd:string, V)) typed.
  EXPECT_EQ(First("rdf_assert('http://e.org/A', 'http://e.org/p', literal(type(xsd:string, q))), "
                  "rdf('http://e.org/A', 'http://e.org/p', L)",
                  "L"),
            "literal(type('http://www.w3.org/2001/XMLSchema#string', q))");
  for (const char* name : {"out.ttl", "out.owl", "out.nt"}) {
    const std::string out = (dir_ / name).string();
    ASSERT_EQ(First("rdf_save('" + out + "', [graph('file://" + (dir_ / "s.ttl").string() +
                        "')]), X = ok",
                    "X"),
              "ok")
        << name;
    auto kb2 = KnowledgeBase::OpenMemory();
    ASSERT_TRUE(kb2.ok());
    auto sols = (*kb2)->AskAll(
        "rdf_load('" + out +
        "'), findall(P-O, (rdf(S, P, O), sub_atom(S, 0, _, _, 'http://e.org/')), L), "
        "length(L, N), "
        "rdf('http://e.org/Counter', 'http://e.org/label', Lab)");
    ASSERT_TRUE(sols.ok() && sols->size() == 1u) << name << ": " << sols.status();
    std::map<std::string, std::string> b;
    for (const auto& v : (*sols)[0].bindings) b[v.name] = v.value.ToText();
    EXPECT_EQ(b["N"], "4") << name;
    EXPECT_EQ(b["Lab"], "literal(type('http://www.w3.org/2001/XMLSchema#string', 'Counter'))")
        << name;
  }
  // Everything (no graph option) as RDF/XML, the format SWI's rdf_save writes.
  EXPECT_EQ(First("rdf_save('" + (dir_ / "all").string() + "'), X = ok", "X"), "ok");
  std::ifstream all(dir_ / "all");
  std::string head;
  std::getline(all, head);
  std::getline(all, head);
  EXPECT_EQ(head, "<rdf:RDF");
}

TEST_F(SemwebFilesTest, FileAccessOffRefusesLoadAndSaveNamingTheServerFlag) {
  Write(dir_ / "s.ttl", std::string(kTtlHead) + "e:a e:b e:c .\n");
  AskOptions off;
  off.file_access = false;
  for (const std::string& goal : {"rdf_load('" + (dir_ / "s.ttl").string() + "')",
                                  "rdf_save('" + (dir_ / "x.owl").string() + "')"}) {
    const std::string e =
        First("catch(" + goal + ", error(E, context(_, M)), true), X = E-M", "X", off);
    EXPECT_NE(e.find("permission_error(access, source_sink, "), std::string::npos) << e;
    EXPECT_NE(e.find("somkb serve --allow-file-access"), std::string::npos) << e;
  }
  EXPECT_FALSE(fs::exists(dir_ / "x.owl"));
  for (const std::string& goal :
       {"exists_file('" + (dir_ / "s.ttl").string() + "')", std::string("getenv('HOME', _)")}) {
    const std::string e = First("catch(" + goal + ", error(E, _), true), X = E", "X", off);
    EXPECT_NE(e.find("permission_error(access, source_sink, "), std::string::npos) << e;
  }
  // File access is on by default (the CLI, an embedding program).
  EXPECT_EQ(First("rdf_load('" + (dir_ / "s.ttl").string() + "'), X = ok", "X"), "ok");
  EXPECT_EQ(First("exists_file('" + (dir_ / "s.ttl").string() + "'), \\+ exists_file('" +
                      (dir_ / "none.ttl").string() + "'), \\+ exists_file('" + dir_.string() +
                      "'), X = ok",
                  "X"),
            "ok");
  ::setenv("SOMKB_SEMWEB_TEST_VAR", "v1", 1);
  EXPECT_EQ(First("getenv('SOMKB_SEMWEB_TEST_VAR', V)", "V"), "v1");
  EXPECT_EQ(First("getenv('SOMKB_NO_SUCH_VARIABLE_X', V)", "V"), "false");
}

// The library predicates KnowRob calls that SWI has in rdfs, rdf_db,
// backcomp and ugraphs, against SWI's documented answers.
TEST_F(SemwebFilesTest, CollectionsLabelsBlankNodesAndUgraphs) {
  Write(dir_ / "l.ttl", std::string(kTtlHead) + "e:s e:list (e:a e:b e:c) .\n");
  ASSERT_EQ(First("rdf_load('" + (dir_ / "l.ttl").string() + "'), X = ok", "X"), "ok");
  EXPECT_EQ(
      First("rdf('http://e.org/s', 'http://e.org/list', L), rdfs_list_to_prolog_list(L, Xs)", "Xs"),
      "['http://e.org/a', 'http://e.org/b', 'http://e.org/c']");
  EXPECT_EQ(First("rdf_match_label(word, cup, 'Red Cup'), rdf_match_label(prefix, re, 'Red Cup'), "
                  "rdf_match_label(exact, 'red cup', 'Red Cup'), "
                  "\\+ rdf_match_label(substring, blue, 'Red Cup'), X = y",
                  "X"),
            "y");
  EXPECT_EQ(First("rdf_bnode(A), rdf_bnode(B), A \\== B, sub_atom(A, 0, 2, _, '_:'), X = y", "X"),
            "y");
  EXPECT_EQ(First("transitive_closure([1-[2], 2-[3], 3-[]], C)", "C"), "[1-[2, 3], 2-[3], 3-[]]");
  EXPECT_EQ(First("del_vertices([1-[2], 2-[3], 3-[]], [2], G)", "G"), "[1-[], 3-[]]");
  EXPECT_EQ(First("vertices([1-[2], 2-[]], V), neighbors(1, [1-[2], 2-[]], N), X = V-N", "X"),
            "[1, 2]-[2]");
  EXPECT_EQ(First("string_to_list(S, [0'a, 0'b])", "S"), "\"ab\"");
}

}  // namespace
}  // namespace somkb::reason
