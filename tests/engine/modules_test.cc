// SPDX-License-Identifier: BSD-3-Clause
//
// Code written for SWI-Prolog's module system, as KnowRob's is: module/2,
// use_module with library paths, Module:Goal, declarations with module
// qualifiers, conditional compilation, rdf_meta expansion, a consulted
// redefinition of an embedder's native, and plunit.
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "engine/engine_test_util.h"

namespace somkb::engine::testing {
namespace {

class ModulesTest : public EngineFixture {
 protected:
  void SetUp() override {
    EngineFixture::SetUp();
    dir_ = std::filesystem::temp_directory_path() /
           ("somkb_modules_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_ / "lib");
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::string Write(const std::string& rel, const std::string& text) {
    auto p = dir_ / rel;
    std::ofstream(p) << text;
    return p.string();
  }
  std::string Consult(const std::string& path) {
    std::vector<Diagnostic> diags;
    Status st = engine_->ConsultFile(path, &diags);
    std::string all;
    for (const auto& d : diags) all += d.ToString() + "\n";
    return st.ok() ? all : "FAILED: " + all;
  }

  std::filesystem::path dir_;
};

TEST_F(ModulesTest, ModuleFileLoadsOnceThroughTheLibraryPath) {
  Write("lib/geo.pl",
        ":- module(geo, [area/2, op(700, xfx, ===>)]).\n"
        ":- use_module(library('semweb/rdf_db')).\n"
        ":- use_module(library(lists)).\n"
        ":- dynamic geo:loads/1.\n"
        ":- thread_local scratch/1.\n"
        ":- meta_predicate twice(0).\n"
        ":- assertz(loads(1)).\n"
        "area(square(S), A) :- A is S * S.\n"
        "twice(G) :- G, G.\n"
        "user:extra(from_geo).\n"
        "a ===> b.\n");
  std::string main = Write("main.pl", ":- asserta(library_directory('" + (dir_ / "lib").string() +
                                          "')).\n"
                                          ":- use_module(library(geo)).\n"
                                          ":- use_module(library(geo), [area/2]).\n"
                                          ":- ensure_loaded(library(geo)).\n");
  EXPECT_EQ(Consult(main), "");
  EXPECT_EQ(Once("findall(N, loads(N), L)"), "L = [1]");  // loaded once
  EXPECT_EQ(Once("geo:area(square(3), A)"), "A = 9");
  EXPECT_EQ(Once("user:geo:area(square(2), A)"), "A = 4");
  EXPECT_EQ(Once("maplist(geo:area, [square(1), square(2)], As)"), "As = [1,4]");
  EXPECT_EQ(Once("extra(X)"), "X = from_geo");
  EXPECT_EQ(Once("X = (a ===> b), (a ===> Y)"), "X = (a===>b), Y = b");
  EXPECT_EQ(Once("assertz(scratch(1)), scratch(X)"), "X = 1");
  EXPECT_EQ(Once("use_module(library(semweb/rdfs))"), "true");
  EXPECT_EQ(Once("catch(use_module(library(no_such_lib_xyz)), error(E, _), true)"),
            "E = existence_error(source_sink,library(no_such_lib_xyz))");
}

TEST_F(ModulesTest, RelativeUseModuleIsRelativeToTheConsultedFile) {
  Write("lib/helper.pl", ":- module(helper, [h/1]).\nh(ok).\n");
  std::string main = Write("lib/main.pl", ":- use_module(helper).\ngo(X) :- helper:h(X).\n");
  EXPECT_EQ(Consult(main), "");
  EXPECT_EQ(Once("go(X)"), "X = ok");
}

TEST_F(ModulesTest, ConditionalCompilationTakesOneBranch) {
  Load(
      ":- if(fail).\n c(if).\n"
      ":- elif(true).\n c(elif).\n"
      "  :- if(true).\n n(inner).\n :- else.\n n(inner_else).\n :- endif.\n"
      ":- else.\n c(else).\n"
      ":- endif.\n"
      ":- if(true).\n d(1).\n :- elif(true).\n d(2).\n :- else.\n d(3).\n :- endif.\n"
      ":- if(fail).\n :- if(true).\n e(never).\n :- endif.\n :- else.\n e(yes).\n :- endif.\n");
  EXPECT_EQ(Once("findall(X, c(X), L)"), "L = [elif]");
  EXPECT_EQ(Once("findall(X, n(X), L)"), "L = [inner]");
  EXPECT_EQ(Once("findall(X, d(X), L)"), "L = [1]");
  EXPECT_EQ(Once("findall(X, e(X), L)"), "L = [yes]");
}

TEST_F(ModulesTest, ConsultedFileRedefinesAnEmbeddersNativeButNotABuiltin) {
  engine_->RegisterDet("owl_has", 3,
                       [](CallContext& c) { return c.UnifyArg(2, c.MakeAtom("native")); });
  EXPECT_EQ(Once("owl_has(a, b, X)"), "X = native");
  std::string owl = Write("owl.pl",
                          ":- module(t20_owl, [owl_has/3]).\n"
                          "owl_has(S, P, local(S, P)).\n");
  std::string out = Consult(owl);
  EXPECT_NE(out.find("redefines somkb's native owl_has/3"), std::string::npos) << out;
  EXPECT_EQ(out.find("FAILED"), std::string::npos) << out;
  EXPECT_EQ(Once("owl_has(a, b, X)"), "X = local(a,b)");
  EXPECT_EQ(Once("t20_owl:owl_has(a, b, X)"), "X = local(a,b)");
  // The engine's own builtins stay static.
  std::string bad = Write("bad.pl", "atom_length(_, 7).\n");
  EXPECT_NE(Consult(bad).find("No permission to modify static procedure `atom_length/2'"),
            std::string::npos);
}

TEST_F(ModulesTest, RdfMetaExpandsDeclaredArgumentsOfSwiCode) {
  // A stand-in for reason's rdf_global_id/2: prefix ex is http://ex.org/.
  engine_->RegisterDet("rdf_global_id", 2, [](CallContext& c) {
    TermRef t = c.Arg(0);
    if (!(t.IsCompound() && t.Name() == ":" && t.Arg(0).IsAtom() && t.Arg(0).AtomText() == "ex" &&
          t.Arg(1).IsAtom()))
      return false;
    return c.UnifyArg(1, c.MakeAtom("http://ex.org/" + std::string(t.Arg(1).AtomText())));
  });
  std::string f = Write("m.pl",
                        ":- module(m, [p/1]).\n"
                        ":- rdf_meta q(r, o), p(t).\n"
                        "q(ex:a, literal(type(ex:int, '1'))).\n"
                        "p(X) :- q(ex:a, X), \\+ q(ex:b, _), findall(Y, q(Y, ex:c), _).\n"
                        "p([ex:l, f(ex:m), other:n]).\n"
                        "r(X) :- X == ex:a.\n");
  EXPECT_EQ(Consult(f), "");
  EXPECT_EQ(Once("clause(q(A, B), true)"),
            "A = 'http://ex.org/a', B = literal(type('http://ex.org/int','1'))");
  EXPECT_EQ(Once("clause(p(X), (q(A, X), \\+ q(B, _), findall(_, q(_, C), _)))"),
            "A = 'http://ex.org/a', B = 'http://ex.org/b', C = 'http://ex.org/c'");
  EXPECT_EQ(Once("clause(p(L), true)"), "L = ['http://ex.org/l',f('http://ex.org/m'),other:n]");
  // Undeclared arguments stay as written.
  EXPECT_EQ(Once("clause(r(_), (_ == Y))"), "Y = ex:a");
}

TEST_F(ModulesTest, PlunitRunsTestsWithTheirOptions) {
  Load(
      ":- begin_tests(demo).\n"
      "test(plain) :- X = 1, X == 1.\n"
      "test(fails, [fail]) :- 1 == 2.\n"
      "test(fails_wrongly, fail) :- true.\n"
      "test(answer, [true(X == 3)]) :- X is 1 + 2.\n"
      "test(wrong_answer, X == 4) :- X is 1 + 2.\n"
      "test(throws, [throws(error(instantiation_error, _))]) :- atom_length(_, _).\n"
      "test(no_throw, [throws(oops)]) :- true.\n"
      "test(blocked, [blocked(later)]) :- fail.\n"
      "test(fixme, [fixme(known)]) :- fail.\n"
      "test(nondet, [nondet]) :- member(_, [1, 2]).\n"
      "helper(1).\n"
      "test(uses_helper) :- helper(1).\n"
      ":- end_tests(demo).\n"
      ":- begin_tests(other).\n"
      "test(one) :- true.\n"
      ":- end_tests(other).\n");
  EXPECT_EQ(Once("catch(test(plain), error(E, _), true)"), "E = existence_error(procedure,test/1)");
  EXPECT_EQ(Once("run_tests"), "false");  // some fail
  auto outcome = [&](const std::string& name) {
    return Once("'$plunit_result'(demo, " + name + ", R)");
  };
  EXPECT_EQ(outcome("plain"), "R = passed");
  EXPECT_EQ(outcome("fails"), "R = passed");
  EXPECT_EQ(outcome("fails_wrongly"), "R = failed(succeeded)");
  EXPECT_EQ(outcome("answer"), "R = passed");
  EXPECT_EQ(outcome("wrong_answer"), "R = failed(wrong_answer(3==4))");
  EXPECT_EQ(outcome("throws"), "R = passed");
  EXPECT_EQ(outcome("no_throw"), "R = failed(no_exception)");
  EXPECT_EQ(outcome("blocked"), "R = blocked(later)");
  EXPECT_EQ(outcome("fixme"), "R = fixme(failed(failed))");
  EXPECT_EQ(outcome("nondet"), "R = passed");
  EXPECT_EQ(outcome("uses_helper"), "R = passed");
  EXPECT_EQ(Once("aggregate_all(count, '$plunit_result'(_, _, _), N)"), "N = 12");
  EXPECT_EQ(Once("run_tests(other)"), "true");
  EXPECT_EQ(Once("run_tests(demo:plain)"), "true");
  EXPECT_EQ(Once("aggregate_all(count, '$plunit_result'(_, _, _), N)"), "N = 1");
}

}  // namespace
}  // namespace somkb::engine::testing
