// SPDX-License-Identifier: BSD-3-Clause
#include "somkb/store/term.h"

#include <gtest/gtest.h>

namespace somkb::store {
namespace {

TEST(TermTest, PlainLiteralGetsXsdString) {
  Term t = Term::Literal("cup");
  EXPECT_EQ(t.datatype, vocab::kXsdString);
  EXPECT_EQ(t.ToNTriples(), "\"cup\"");
}

TEST(TermTest, LanguageLiteralIsLangString) {
  Term t = Term::LangLiteral("Tasse", "de");
  EXPECT_EQ(t.datatype, vocab::kRdfLangString);
  EXPECT_EQ(t.ToNTriples(), "\"Tasse\"@de");
}

TEST(TermTest, NTriplesEscapesQuotesAndNewlines) {
  Term t = Term::Literal("a \"b\"\nc\\", "http://example.org/unit#m");
  EXPECT_EQ(t.ToNTriples(), "\"a \\\"b\\\"\\nc\\\\\"^^<http://example.org/unit#m>");
  EXPECT_EQ(Term::Iri("http://x/a b").ToNTriples(), "<http://x/a\\u0020b>");
  EXPECT_EQ(Term::Blank("n1").ToNTriples(), "_:n1");
}

TEST(TermTest, TypedFactoriesUseXsdTypes) {
  EXPECT_EQ(Term::Integer(-42).value, "-42");
  EXPECT_EQ(Term::Integer(-42).datatype, vocab::kXsdInteger);
  EXPECT_EQ(Term::Boolean(true).value, "true");
  EXPECT_EQ(Term::Double(0.5).value, "0.5");
  EXPECT_EQ(Term::Double(2).value, "2.0");
  EXPECT_EQ(Term::Double(2).datatype, vocab::kXsdDouble);
}

TEST(TermTest, AsDoubleReadsNumericLiterals) {
  EXPECT_DOUBLE_EQ(*TermView(Term::Literal("0.25", std::string(vocab::kXsdFloat))).AsDouble(),
                   0.25);
  EXPECT_DOUBLE_EQ(*TermView(Term::Literal(" 3 ", std::string(vocab::kXsdInteger))).AsDouble(),
                   3.0);
  EXPECT_DOUBLE_EQ(*TermView(Term::Literal("1e3")).AsDouble(),
                   1000.0);  // untyped, as KnowRob writes
  EXPECT_FALSE(TermView(Term::Literal("abc", std::string(vocab::kXsdDouble))).AsDouble());
  EXPECT_FALSE(TermView(Term::Iri("http://x/1")).AsDouble());
  EXPECT_FALSE(TermView(Term::LangLiteral("1", "en")).AsDouble());
}

TEST(TermTest, HashAgreesForTermAndView) {
  Term t = Term::Literal("1.0", std::string(vocab::kXsdFloat));
  EXPECT_EQ(HashTerm(t), HashTerm(TermView(t)));
  EXPECT_NE(HashTerm(t), HashTerm(Term::Literal("1.0", std::string(vocab::kXsdDouble))));
  EXPECT_NE(HashTerm(Term::Iri("x")), HashTerm(Term::Blank("x")));
}

}  // namespace
}  // namespace somkb::store
