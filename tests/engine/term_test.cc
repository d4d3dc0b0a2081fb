// SPDX-License-Identifier: BSD-3-Clause
#include "somkb/engine/term.h"

#include <gtest/gtest.h>

namespace somkb::engine {
namespace {

TEST(TermTest, AtomsAreInternedOnce) {
  AtomId a = InternAtom("cupboard");
  EXPECT_EQ(a, InternAtom("cupboard"));
  EXPECT_NE(a, InternAtom("drawer"));
  EXPECT_EQ(AtomName(a), "cupboard");
}

TEST(TermTest, OwnedTermsPrintAsWriteq) {
  OwnedTerm t =
      OwnedTerm::Compound("f", {OwnedTerm::Atom("A b"), OwnedTerm::Int(-3),
                                OwnedTerm::List({OwnedTerm::Float(1.0), OwnedTerm::String("s")})});
  EXPECT_EQ(t.ToString(), "f('A b',-3,[1.0,\"s\"])");
  TermRef r = t.ref();
  ASSERT_TRUE(r.IsCompound());
  EXPECT_EQ(r.Name(), "f");
  EXPECT_EQ(r.Arity(), 3u);
  EXPECT_EQ(r.Arg(1).IntValue(), -3);
  EXPECT_TRUE(r.Arg(2).IsListCell());
  EXPECT_EQ(r.Arg(2).Arg(1).Arg(0).StringValue(), "s");
  EXPECT_EQ(OwnedTerm::Compound("-", {OwnedTerm::Int(1)}).ToString(), "- 1");
  EXPECT_EQ(OwnedTerm::Compound("-", {OwnedTerm::Atom("a"), OwnedTerm::Int(-1)}).ToString(),
            "a- -1");
  EXPECT_EQ(OwnedTerm::Float(1e22).ToString(), "1.0e22");
  EXPECT_EQ(OwnedTerm::Float(0.1).ToString(), "0.1");
}

}  // namespace
}  // namespace somkb::engine
