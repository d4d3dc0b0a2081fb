// SPDX-License-Identifier: BSD-3-Clause
//
// The reader (syntax, operators, flags, error positions, continued loading)
// and the writer (writeq/print/write_canonical round trips).
#include <gtest/gtest.h>

#include "engine_test_util.h"

namespace somkb::engine {
namespace {

using testing::EngineFixture;

class ReaderTest : public EngineFixture {};
class WriterTest : public EngineFixture {};

TEST_F(ReaderTest, ReportsEverySyntaxErrorWithPositionAndKeepsLoading) {
  std::vector<Diagnostic> diags;
  Status st =
      engine_->ConsultText("p(1).\np(2 .\nq(X) :- .\np(3).\nr('unterminated).\n", "kb.pl", &diags);
  EXPECT_FALSE(st.ok());
  std::vector<Diagnostic> errors;
  for (const Diagnostic& d : diags) {
    if (d.severity == Diagnostic::Severity::kError) errors.push_back(d);
  }
  ASSERT_GE(errors.size(), 3u) << st;
  EXPECT_EQ(errors[0].location.file, "kb.pl");
  EXPECT_EQ(errors[0].location.line, 2);
  EXPECT_EQ(errors[0].location.column, 5);
  EXPECT_NE(errors[0].message.find("expected"), std::string::npos) << errors[0].message;
  EXPECT_EQ(errors[1].location.line, 3);
  EXPECT_EQ(errors[2].location.line, 5);
  EXPECT_NE(st.message().find("kb.pl:2:5"), std::string::npos) << st.message();
  // Clauses around the errors were loaded.
  EXPECT_EQ(All("p(X)"), (std::vector<std::string>{"X = 1", "X = 3"}));
}

TEST_F(ReaderTest, StandardSyntax) {
  EXPECT_EQ(Once("X = 0'a"), "X = 97");
  EXPECT_EQ(Once("X = 0' "), "X = 32");
  EXPECT_EQ(Once("X = 0'\\n"), "X = 10");
  EXPECT_EQ(Once("X = 0x1F"), "X = 31");
  EXPECT_EQ(Once("X = 0b101"), "X = 5");
  EXPECT_EQ(Once("X = 0o17"), "X = 15");
  EXPECT_EQ(Once("X = 1.5e3"), "X = 1500.0");
  EXPECT_EQ(Once("X = 'it''s'"), "X = 'it\\'s'");
  EXPECT_EQ(Once("X = 'a\\tb'"), "X = 'a\\tb'");
  EXPECT_EQ(Once("X = \"text\", string(X)"), "X = \"text\"");
  EXPECT_EQ(Once("X = {a, b}"), "X = {a,b}");
  EXPECT_EQ(Once("X = [1, 2 | T]"), "X = [1,2|T]");
  EXPECT_EQ(Once("X = - 1, X = -(1)"), "X = - 1");
  EXPECT_EQ(Once("X = -1, integer(X)"), "X = -1");
  EXPECT_EQ(Once("X = a- -1"), "X = a- -1");
  EXPECT_EQ(Once("X = (a :- b, c ; d -> e)"), "X = (a:-b,c;d->e)");
  EXPECT_EQ(Once("X = f(;, '|', [])"), "X = f(;,'|',[])");
  EXPECT_EQ(Once("X = \\+ a"), "X = (\\+a)");
  EXPECT_EQ(Once("X = f(a :- b, c)"), "X = f((a:-b),c)");
  EXPECT_EQ(Once("X = [a :- b | T]"), "X = [(a:-b)|T]");
  EXPECT_EQ(Once("X = (a | b)"), "X = (a;b)");
  EXPECT_EQ(Once("X = /* block */ a % line\n"), "X = a");
  EXPECT_EQ(Once("X = 9223372036854775807"), "X = 9223372036854775807");
  EXPECT_NE(Once("X = 9223372036854775808").find("syntax"), std::string::npos);
  EXPECT_EQ(Once("X = f(a"),
            "syntax: syntax error in goal at column 8: expected ',' or ')' in the arguments (goal: "
            "X = f(a)");
}

TEST_F(ReaderTest, OperatorsAndFlags) {
  Load(":- op(700, xfx, ===>).\n:- op(200, xfy, on).\nrule(a ===> b on c).\n");
  EXPECT_EQ(Once("rule(X ===> Y)"), "X = a, Y = b on c");
  EXPECT_EQ(Once("rule(R), R =.. L"), "R = (a===>b on c), L = [===>,a,b on c]");
  EXPECT_EQ(Once("current_op(P, T, ===>)"), "P = 700, T = xfx");
  Load(":- set_prolog_flag(double_quotes, codes).\ncodes(\"ab\").\n");
  EXPECT_EQ(Once("codes(X)"), "X = [97,98]");
  Load(
      ":- set_prolog_flag(double_quotes, chars).\nchars(\"ab\").\n:- "
      "set_prolog_flag(double_quotes, string).\n");
  EXPECT_EQ(Once("chars(X)"), "X = [a,b]");
  EXPECT_EQ(Once("current_prolog_flag(double_quotes, F)"), "F = string");
  EXPECT_NE(Once("op(1201, xfx, foo)").find("domain_error(operator_priority,1201)"),
            std::string::npos);
  EXPECT_NE(Once("op(700, xfx, ',')").find("permission_error(modify,operator,',')"),
            std::string::npos);
}

TEST_F(ReaderTest, DirectivesWarnAndSingletonsAreReported) {
  std::vector<Diagnostic> diags;
  Status st = engine_->ConsultText(":- fail.\np(X) :- q.\nq.\n", "d.pl", &diags);
  EXPECT_FALSE(st.ok());
  ASSERT_EQ(diags.size(), 2u);
  EXPECT_EQ(diags[0].message, "Goal (directive) failed: user:fail");
  EXPECT_EQ(diags[0].location.line, 1);
  EXPECT_EQ(diags[1].message, "Singleton variables: [X]");
  EXPECT_EQ(diags[1].severity, Diagnostic::Severity::kWarning);
}

TEST_F(ReaderTest, InitializationRunsAfterLoad) {
  Load(":- initialization(p(1)).\n:- dynamic seen/1.\np(X) :- assertz(seen(X)).\n");
  EXPECT_EQ(Once("seen(X)"), "X = 1");
}

TEST_F(WriterTest, WriteqQuotesAndRoundTrips) {
  const char* terms[] = {
      "f('A', b, 'hello world', [], '[]', {}, 'don''t')",
      "[a, 'B'|c]",
      "- (1)",
      "- a",
      "1 - -1",
      "a = \\+ b",
      "f((a, b))",
      "f((a :- b))",
      "(a, b)",
      "2 * (3 + 4)",
      "(2 * 3) + 4",
      "- (- a)",
      "2 ** -1",
      "1.0e10",
      "\"str\\\"ing\"",
      "f(-)",
      "'\\n'",
      "a:b:c",
      "(a:-b)",
      "[(a, b)]",
      "f(a;b)",
      // Found by fuzz_prolog: written "\+(a->b)is c", this read back as
      // is(\+(a->b), c): the operand starts with a parenthesis it does not close.
      "\\+ ((a -> b) is c)",
      "- ((a , b) = c)",
      "\\+ ((a :- b) = c)",
  };
  for (const char* t : terms) {
    // Round trip through the writer and the reader in one engine.
    Load("");
    std::string out = Output(std::string("writeq(") + t + ")");
    std::string atom;
    for (char ch : out) {
      if (ch == '\'' || ch == '\\') atom.push_back('\\');
      atom.push_back(ch);
    }
    std::string back =
        Once("X = (" + std::string(t) + "), term_to_atom(Y, '" + atom + "'), X == Y");
    EXPECT_NE(back, "false") << t << " printed as " << out;
    EXPECT_EQ(back.find("error"), std::string::npos) << t << " printed as " << out << ": " << back;
  }
  EXPECT_EQ(Output("writeq(f('A', b, 'hello world', [], {}, 'don''t'))"),
            "f('A',b,'hello world',[],{},'don\\'t')");
  EXPECT_EQ(Output("writeq(- (1))"), "- 1");
  EXPECT_EQ(Output("writeq(1 - -1)"), "1- -1");
  EXPECT_EQ(Output("writeq(- (- a))"), "- -a");
  EXPECT_EQ(Output("writeq(2*(3+4))"), "2*(3+4)");
  EXPECT_EQ(Output("writeq(f((a,b)))"), "f((a,b))");
  EXPECT_EQ(Output("writeq(1.0e10)"), "10000000000.0");
  EXPECT_EQ(Output("writeq(1.0e22)"), "1.0e22");
  EXPECT_EQ(Output("writeq(a=b)"), "a=b");
  EXPECT_EQ(Output("writeq(X is 1 + 2)").substr(0, 2), "_G");
  EXPECT_EQ(Output("writeq('$VAR'(1))"), "B");
  EXPECT_EQ(Output("print('$VAR'(27))"), "B1");
  EXPECT_EQ(Output("write_canonical([a, 'B'|c])"), "[a,'B'|c]");
  EXPECT_EQ(Output("write_canonical(1+2)"), "+(1,2)");
  EXPECT_EQ(Output("write_canonical('$VAR'(1))"), "'$VAR'(1)");
  EXPECT_EQ(Output("write('hello world')"), "hello world");
  EXPECT_EQ(Output("write(\"s\")"), "s");
  EXPECT_EQ(Output("write_term(f(a, g(b, h(c))), [max_depth(2)])"), "f(a,g(...,...))");
  EXPECT_EQ(Output("write_term([1,2,3,4,5], [max_depth(3)])"), "[1,2|...]");
  EXPECT_EQ(Output("writeq(f(',', (;), '|', (:-), [:-]))"), "f(',',;,'|',:-,[:-])");
  EXPECT_EQ(Output("writeq(1 - (:-))"), "1-(:-)");
  EXPECT_EQ(Output("write_term(1+2, [ignore_ops(true)])"), "+(1,2)");
}

}  // namespace
}  // namespace somkb::engine
