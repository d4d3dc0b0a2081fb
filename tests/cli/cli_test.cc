// SPDX-License-Identifier: BSD-3-Clause
//
// The somkb command line, end to end: every case runs the real binary
// (SOMKB_EXE) in a fresh temporary directory and checks what it prints and
// its exit code (0 solution / success, 1 no solution, 2 error).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "cli/run_somkb.h"
#include "somkb/config.h"
#include "somkb/store/triple_store.h"
#include "somkb/store/write_batch.h"

namespace {

namespace fs = std::filesystem;
using somkb::cli_testing::Outcome;
using somkb::cli_testing::ReadFile;
using somkb::cli_testing::RunSomkb;

void WriteFile(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::stringstream in(text);
  std::string line;
  while (std::getline(in, line)) lines.push_back(line);
  return lines;
}

class CliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("somkb_cli_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    db_ = (dir_ / "kb.db").string();
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Runs `somkb ARGS...` in dir_; stdout and stderr go to files read back.
  Outcome Somkb(const std::vector<std::string>& args) const {
    return RunSomkb(SOMKB_EXE, args, dir_);
  }
  Outcome Query(const std::vector<std::string>& extra) const {
    std::vector<std::string> args = {"--kb", db_, "query"};
    args.insert(args.end(), extra.begin(), extra.end());
    return Somkb(args);
  }
  void LoadKitchen() const {
    Outcome r = Somkb({"--kb", db_, "load", kKitchen});
    ASSERT_EQ(r.code, 0) << r.err;
  }

  const std::string kKitchen = std::string(SOMKB_SOURCE_DIR) + "/data/kitchen.ttl";
  const std::string kKnowRob = std::string(SOMKB_SHARED_DIR) + "/data/knowrob/";
  fs::path dir_;
  std::string db_;
};

TEST_F(CliTest, LoadsTurtleAndOwlAndReportsStats) {
  Outcome ttl = Somkb({"--kb", db_, "load", kKitchen});
  ASSERT_EQ(ttl.code, 0) << ttl.err;
  EXPECT_NE(ttl.out.find("2312 triples read, 2312 new, into <http://somkb.org/graph/A> (turtle)"),
            std::string::npos)
      << ttl.out;
  // Loading the same file again adds nothing.
  Outcome again = Somkb({"--kb", db_, "load", kKitchen});
  ASSERT_EQ(again.code, 0) << again.err;
  EXPECT_NE(again.out.find("2312 triples read, 0 new"), std::string::npos) << again.out;
  if (fs::exists(kKnowRob + "test_comp_spatial.owl")) {
    Outcome owl = Somkb({"--kb", db_, "load", "--graph", "S", kKnowRob + "test_comp_spatial.owl"});
    ASSERT_EQ(owl.code, 0) << owl.err;
    EXPECT_NE(owl.out.find("into <http://somkb.org/graph/S> (rdfxml)"), std::string::npos)
        << owl.out;
  }
  Outcome stats = Somkb({"--kb", db_, "stats"});
  ASSERT_EQ(stats.code, 0) << stats.err;
  EXPECT_NE(stats.out.find("<http://somkb.org/graph/A>: 2312"), std::string::npos) << stats.out;
  EXPECT_NE(stats.out.find("rule sources:   0"), std::string::npos) << stats.out;
  // A missing file: exit 2, named, nothing stored.
  Outcome missing = Somkb({"--kb", db_, "load", "no_such_file.ttl"});
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.err.find("no_such_file.ttl"), std::string::npos) << missing.err;
  // stats on a KB that does not exist says how to create one.
  Outcome none = Somkb({"--kb", (dir_ / "none.db").string(), "stats"});
  EXPECT_EQ(none.code, 2);
  EXPECT_NE(none.err.find("load FILE"), std::string::npos) << none.err;
}

// The T graph's line of `somkb stats` ("" when there is none).
std::string TGraphLine(const std::string& stats) {
  for (const std::string& l : Lines(stats)) {
    if (l.find("<http://somkb.org/graph/T>") != std::string::npos) return l;
  }
  return "";
}

TEST_F(CliTest, EveryCommandCreatesTheSameKb) {
  const std::string by_load = (dir_ / "load.db").string();
  const std::string by_query = (dir_ / "query.db").string();
  ASSERT_EQ(Somkb({"--kb", by_load, "-q", "load", kKitchen}).code, 0);
  ASSERT_EQ(Somkb({"--kb", by_query, "-q", "query", "true"}).code, 0);
  const std::string t_load = TGraphLine(Somkb({"--kb", by_load, "stats"}).out);
  const std::string t_query = TGraphLine(Somkb({"--kb", by_query, "stats"}).out);
  EXPECT_NE(t_query, "");
  EXPECT_EQ(t_load, t_query);
  if (!SOMKB_HAVE_MAPPING) GTEST_SKIP() << "built without the mapping pipeline: no import";
  const std::string by_import = (dir_ / "import.db").string();
  ASSERT_EQ(Somkb({"-q", "simulate", "--seed", "3", "--frames", "3", "--out", "cap"}).code, 0);
  Outcome imp = Somkb({"--kb", by_import, "-q", "import", "cap"});
  ASSERT_EQ(imp.code, 0) << imp.err;
  EXPECT_EQ(TGraphLine(Somkb({"--kb", by_import, "stats"}).out), t_query);
}

TEST_F(CliTest, LoadedRuleFilesPersistAcrossReopen) {
  LoadKitchen();
  WriteFile(dir_ / "robot.pl",
            "% rules of the robot\n"
            "graspable(X) :- rdfs_individual_of(X, knowrob:'Cup').\n"
            "likes(robot, cups).\n");
  Outcome load = Somkb({"--kb", db_, "load", "robot.pl"});
  ASSERT_EQ(load.code, 0) << load.err;
  EXPECT_NE(load.out.find("robot.pl"), std::string::npos);
  // A new process opens the KB and sees the rules, on the KB's data.
  Outcome q = Query({"likes(robot, X)"});
  EXPECT_EQ(q.code, 0) << q.err;
  EXPECT_EQ(q.out, "X = cups.\n");
  Outcome cups = Query({"graspable(knowrob:'Cup67')"});
  EXPECT_EQ(cups.code, 0) << cups.err;
  EXPECT_EQ(cups.out, "true.\n");
  Outcome stats = Somkb({"--kb", db_, "stats"});
  EXPECT_NE(stats.out.find("rule sources:   1"), std::string::npos) << stats.out;

  // Loading a changed file of the same name replaces the stored rules.
  WriteFile(dir_ / "robot.pl", "likes(robot, plates).\n");
  ASSERT_EQ(Somkb({"--kb", db_, "load", "robot.pl"}).code, 0);
  EXPECT_EQ(Query({"likes(robot, X)"}).out, "X = plates.\n");

  // A syntax error: exit 2 naming file:line:column; nothing stored, the KB still opens.
  WriteFile(dir_ / "bad.pl", "ok(1).\nbroken(( .\n");
  Outcome bad = Somkb({"--kb", db_, "load", "bad.pl"});
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("bad.pl:2:"), std::string::npos) << bad.err;
  // A directive that raises an error is caught at load, not at the next open.
  WriteFile(dir_ / "throws.pl", ":- throw(oops).\nq(1).\n");
  Outcome throws = Somkb({"--kb", db_, "load", "throws.pl"});
  EXPECT_EQ(throws.code, 2);
  EXPECT_NE(throws.err.find("throws.pl:1"), std::string::npos) << throws.err;
  Outcome after = Query({"likes(robot, X)"});
  EXPECT_EQ(after.code, 0) << after.err;
  EXPECT_EQ(after.out, "X = plates.\n");
  EXPECT_NE(Somkb({"--kb", db_, "stats"}).out.find("rule sources:   1"), std::string::npos);
}

// A rule source stored by an older somkb that no longer loads makes every
// open fail; loading a fixed file of the same name repairs the KB.
TEST_F(CliTest, BrokenStoredRuleSourceCanBeReplaced) {
  LoadKitchen();
  {
    auto store = somkb::store::TripleStore::Open(db_);
    ASSERT_TRUE(store.ok()) << store.status();
    somkb::store::WriteBatch batch;
    batch.PutRuleSource("robot.pl", ":- throw(broken).\n");
    ASSERT_TRUE((*store)->Commit(batch).ok());
  }
  Outcome q = Query({"true"});
  EXPECT_EQ(q.code, 2);
  EXPECT_NE(q.err.find("'robot.pl'"), std::string::npos) << q.err;
  WriteFile(dir_ / "robot.pl", "likes(robot, cups).\n");
  Outcome fix = Somkb({"--kb", db_, "load", "robot.pl"});
  EXPECT_EQ(fix.code, 0) << fix.err;
  Outcome after = Query({"likes(robot, X)"});
  EXPECT_EQ(after.code, 0) << after.err;
  EXPECT_EQ(after.out, "X = cups.\n");
}

TEST_F(CliTest, ExportsTurtleAndNTriplesThatLoadBack) {
  LoadKitchen();
  Outcome nt = Somkb({"--kb", db_, "export", "--format", "ntriples", "--graph", "A"});
  ASSERT_EQ(nt.code, 0) << nt.err;
  const auto lines = Lines(nt.out);
  EXPECT_EQ(lines.size(), 2312u);
  for (const auto& l : lines) {
    ASSERT_TRUE(l.size() > 2 && l.compare(l.size() - 2, 2, " .") == 0) << l;
  }
  EXPECT_NE(nt.out.find("<http://knowrob.org/kb/knowrob.owl#Cup67> "
                        "<http://www.w3.org/1999/02/22-rdf-syntax-ns#type> "
                        "<http://knowrob.org/kb/knowrob.owl#Cup> ."),
            std::string::npos);
  Outcome ttl =
      Somkb({"--kb", db_, "export", "--format", "turtle", "--graph", "A", "kitchen_out.ttl"});
  ASSERT_EQ(ttl.code, 0) << ttl.err;
  const std::string text = ReadFile(dir_ / "kitchen_out.ttl");
  EXPECT_NE(text.find("@prefix"), std::string::npos);
  Outcome xml =
      Somkb({"--kb", db_, "export", "--format", "rdfxml", "--graph", "A", "kitchen_out.owl"});
  ASSERT_EQ(xml.code, 0) << xml.err;
  EXPECT_NE(ReadFile(dir_ / "kitchen_out.owl").find("<rdf:RDF"), std::string::npos);
  // The three exports load back into a new KB with every triple.
  for (const char* file : {"kitchen_out.ttl", "kitchen_out.nt", "kitchen_out.owl"}) {
    if (std::string(file) == "kitchen_out.nt") WriteFile(dir_ / file, nt.out);
    const std::string db2 = (dir_ / (std::string(file) + ".db")).string();
    Outcome back = Somkb({"--kb", db2, "load", file});
    ASSERT_EQ(back.code, 0) << back.err;
    EXPECT_NE(back.out.find("2312 triples read, 2312 new"), std::string::npos)
        << file << ": " << back.out;
  }
  Outcome bad = Somkb({"--kb", db_, "export", "--format", "jsonld"});
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("turtle, ntriples or rdfxml"), std::string::npos) << bad.err;
  Outcome no_graph = Somkb({"--kb", db_, "export", "--graph", "http://example.org/none"});
  EXPECT_EQ(no_graph.code, 2);
  EXPECT_NE(no_graph.err.find("somkb stats"), std::string::npos) << no_graph.err;
}

// owl:imports on request: package://PKG/path through --owl-path (a folder of
// packages), a relative import next to the importing file, each file once
// (a cycle included), and a missing import named with what to do.
TEST_F(CliTest, FollowImportsResolvesPackageUrlsAndNamesWhatIsMissing) {
  const fs::path pkgs = dir_ / "pkgs";
  fs::create_directories(pkgs / "base_pkg" / "owl");
  fs::create_directories(dir_ / "maps");
  auto owl = [](const std::string& about, const std::string& body) {
    return "<?xml version=\"1.0\"?>\n<rdf:RDF "
           "xmlns:rdf=\"http://www.w3.org/1999/02/22-rdf-syntax-ns#\" "
           "xmlns:owl=\"http://www.w3.org/2002/07/owl#\" xmlns:e=\"http://e.org/\">\n"
           "<owl:Ontology rdf:about=\"" +
           about + "\">\n" + body + "</owl:Ontology>\n</rdf:RDF>\n";
  };
  WriteFile(dir_ / "maps" / "map.owl",
            owl("http://e.org/map",
                "<owl:imports rdf:resource=\"package://base_pkg/owl/base.owl\"/>\n"
                "<owl:imports rdf:resource=\"addon.owl\"/>\n"
                "<owl:imports rdf:resource=\"package://nowhere_pkg/owl/gone.owl\"/>\n"));
  WriteFile(dir_ / "maps" / "addon.owl",
            owl("http://e.org/addon",
                "<owl:imports rdf:resource=\"package://base_pkg/owl/base.owl\"/>\n"
                "<e:tag>addon</e:tag>\n"));
  WriteFile(pkgs / "base_pkg" / "owl" / "base.owl",
            owl("http://e.org/base", "<owl:imports rdf:resource=\"file://" +
                                         (dir_ / "maps" / "map.owl").string() +
                                         "\"/>\n<e:tag>base</e:tag>\n"));
  Outcome r = Somkb({"--kb", db_, "load", "--follow-imports", "--owl-path", pkgs.string(),
                     (dir_ / "maps" / "map.owl").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("base.owl: 3 triples read"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("addon.owl: 3 triples read"), std::string::npos) << r.out;
  EXPECT_EQ(Lines(r.out).size(), 4u) << r.out;  // map, base, addon (once each), the summary
  EXPECT_NE(r.err.find("owl:imports <package://nowhere_pkg/owl/gone.owl> not found; add the "
                       "folder holding it with --owl-path DIR"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.out.find("1 owl:imports not found"), std::string::npos) << r.out;
  Outcome q = Query({"findall(T, rdf('http://e.org/base', 'http://e.org/tag', literal(T)), L)"});
  EXPECT_NE(q.out.find("L = [base]"), std::string::npos) << q.out << q.err;
  // Without the flag nothing but the named file is loaded; the imports are only recorded.
  const std::string db2 = (dir_ / "plain.db").string();
  Outcome p = Somkb({"--kb", db2, "load", (dir_ / "maps" / "map.owl").string()});
  ASSERT_EQ(p.code, 0) << p.err;
  EXPECT_NE(p.out.find("recorded, not fetched"), std::string::npos) << p.out;
  EXPECT_EQ(p.out.find("base.owl: "), std::string::npos) << p.out;
}

TEST_F(CliTest, QueryTextAndJson) {
  LoadKitchen();
  Outcome text = Query({"member(X-Y, [1-a, 2.5-'Hello World', \"s\"-[x, y]])"});
  EXPECT_EQ(text.code, 0) << text.err;
  EXPECT_EQ(text.out,
            "X = 1,\nY = a ;\n"
            "X = 2.5,\nY = 'Hello World' ;\n"
            "X = \"s\",\nY = [x, y].\n");
  Outcome json = Query({"member(X-Y, [1-a, 2.5-f(b), \"s\"-[x, 7]])", "--format", "json"});
  EXPECT_EQ(json.code, 0) << json.err;
  EXPECT_EQ(json.out,
            "{\"X\":1,\"Y\":\"a\"}\n"
            "{\"X\":2.5,\"Y\":{\"functor\":\"f\",\"args\":[\"b\"]}}\n"
            "{\"X\":\"s\",\"Y\":[\"x\",7]}\n");
  // IRIs are full IRI strings in JSON, quoted atoms in text.
  Outcome iri = Query({"rdf_has(knowrob:'Cup67', rdf:type, C)", "--format", "json"});
  EXPECT_EQ(iri.code, 0) << iri.err;
  EXPECT_NE(iri.out.find("{\"C\":\"http://knowrob.org/kb/knowrob.owl#Cup\"}"), std::string::npos)
      << iri.out;
  Outcome yes = Query({"true"});
  EXPECT_EQ(yes.code, 0);
  EXPECT_EQ(yes.out, "true.\n");
  // No solution: "false." in text, nothing in JSON, exit 1 either way.
  Outcome no = Query({"member(X, [])"});
  EXPECT_EQ(no.code, 1);
  EXPECT_EQ(no.out, "false.\n");
  Outcome no_json = Query({"fail", "--format", "json"});
  EXPECT_EQ(no_json.code, 1);
  EXPECT_EQ(no_json.out, "");
  // The final '.' is optional.
  EXPECT_EQ(Query({"X = 1."}).out, "X = 1.\n");
}

TEST_F(CliTest, QueryLimitTimeAndRules) {
  LoadKitchen();
  Outcome limited = Query({"between(1, 100, X)", "--limit", "2"});
  EXPECT_EQ(limited.code, 0) << limited.err;
  EXPECT_EQ(limited.out, "X = 1 ;\nX = 2.\n");
  // --time sets the time of holds/1: what stood on the counter at t0 and now.
  const std::string goal =
      "findall(N, (holds(on_Physical(X, knowrob:'CounterTop1')), rdf_global_id(knowrob:N, X)), "
      "_L), "
      "sort(_L, OnCounter)";
  Outcome t0 = Query({goal, "--time", "1700000000"});
  EXPECT_EQ(t0.code, 0) << t0.err;
  EXPECT_EQ(t0.out, "OnCounter = ['Cup67', 'MicrowaveOven1', 'Mug1', 'Plate2'].\n");
  Outcome tp = Query({goal, "--time", "timepoint_1700000000"});
  EXPECT_EQ(tp.out, t0.out);
  Outcome now = Query({goal});
  EXPECT_EQ(now.code, 0) << now.err;
  EXPECT_EQ(now.out, "OnCounter = ['MicrowaveOven1', 'Plate2'].\n");
  Outcome bad_time = Query({goal, "--time", "yesterday"});
  EXPECT_EQ(bad_time.code, 2);
  EXPECT_NE(bad_time.err.find("--time 'yesterday'"), std::string::npos) << bad_time.err;
  // -c rules are consulted for this query only.
  WriteFile(dir_ / "extra.pl", "fav(cup67).\n");
  Outcome with_rules = Query({"fav(X)", "-c", "extra.pl"});
  EXPECT_EQ(with_rules.code, 0) << with_rules.err;
  EXPECT_EQ(with_rules.out, "X = cup67.\n");
  Outcome without = Query({"catch(fav(X), error(existence_error(_, _), _), fail)"});
  EXPECT_EQ(without.code, 1) << without.err;
  Outcome missing_rules = Query({"true", "-c", "nope.pl"});
  EXPECT_EQ(missing_rules.code, 2);
  EXPECT_NE(missing_rules.err.find("nope.pl"), std::string::npos);
}

TEST_F(CliTest, QueryErrorsExitTwoAndNameThePosition) {
  LoadKitchen();
  Outcome syntax = Query({"rdf_has(X, rdf:type"});
  EXPECT_EQ(syntax.code, 2);
  EXPECT_EQ(syntax.out, "");
  EXPECT_NE(syntax.err.find("column 20"), std::string::npos) << syntax.err;
  Outcome op = Query({"member(X, [1,2]), , true"});
  EXPECT_EQ(op.code, 2);
  EXPECT_NE(op.err.find("column 19"), std::string::npos) << op.err;
  // An uncaught Prolog error names the error term.
  Outcome unknown = Query({"no_such_predicate(X)"});
  EXPECT_EQ(unknown.code, 2);
  EXPECT_NE(unknown.err.find("no_such_predicate/1"), std::string::npos) << unknown.err;
  // A usage error (unknown option) is exit 2 too.
  Outcome usage = Query({"true", "--format", "xml"});
  EXPECT_EQ(usage.code, 2);
  // Without --kb the query runs on a fresh in-memory KB with the ontology.
  Outcome mem = Somkb({"query", "rdfs_subclass_of(knowrob:'Drawer', knowrob:'Container')"});
  EXPECT_EQ(mem.code, 0) << mem.err;
}

// Every golden query through `somkb query` gives its .expected text.
TEST_F(CliTest, GoldenQueriesThroughTheBinary) {
  LoadKitchen();
  const fs::path qdir = fs::path(SOMKB_SOURCE_DIR) / "queries";
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(qdir)) {
    if (e.path().extension() == ".pl") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  ASSERT_GE(files.size(), 11u);
  for (const fs::path& file : files) {
    std::string goal;
    for (const auto& line : Lines(ReadFile(file))) {
      if (!line.empty() && line[0] != '%') goal += line + " ";
    }
    const std::string expected = ReadFile(fs::path(file).replace_extension(".expected"));
    Outcome r = Query({goal});
    EXPECT_EQ(r.out, expected) << file.filename() << ": " << r.err;
    EXPECT_EQ(r.code, expected == "false.\n" ? 1 : 0) << file.filename() << ": " << r.err;
  }
}

}  // namespace
