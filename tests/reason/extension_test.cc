// SPDX-License-Identifier: BSD-3-Clause
//
// The extension point: a module registers a builtin and a rule file; a KB
// opened afterwards answers through both (and the builtin reads the query's
// snapshot and writes through the KB); a KB opened without it does not.
#include "somkb/reason/extension.h"

#include <gtest/gtest.h>

#include "somkb/engine/builtin.h"
#include "somkb/engine/engine.h"
#include "somkb/reason/knowledge_base.h"
#include "somkb/som/vocabulary.h"

namespace somkb::reason {
namespace {

constexpr const char* kName = "test_extension";

// test_triple_count(-N): the number of triples in the query's snapshot.
bool TripleCount(engine::CallContext& ctx) {
  KbAccess& kb = Access(ctx);
  std::uint64_t n = 0;
  kb.snapshot().Scan(store::QuadPattern{}, [&](const store::Quad&) {
    ++n;
    return true;
  });
  return ctx.UnifyArg(0, ctx.MakeInt(static_cast<std::int64_t>(n)));
}

// test_mark(+Iri): records Iri a knowrob:Cup through the KB's write path.
bool Mark(engine::CallContext& ctx) {
  KbAccess& kb = Access(ctx);
  engine::TermRef t = ctx.Arg(0);
  if (!t.IsAtom()) ctx.ThrowTypeError("atom", t);
  const std::string iri(t.AtomText());
  Status st = kb.Record([&](som::Writer& w) {
    w.Individual(iri, som::vocab::Knowrob("Cup"), "marked");
    return Status::Ok();
  });
  if (!st.ok()) ctx.ThrowResourceError(st.message());
  return true;
}

Extension TestExtension() {
  Extension e;
  e.name = kName;
  e.register_builtins = [](engine::Engine& engine) {
    engine.RegisterDet("test_triple_count", 1, TripleCount);
    engine.RegisterDet("test_mark", 1, Mark);
    return Status::Ok();
  };
  e.rule_files = {{"test_extension.pl",
                   "test_has_triples :- test_triple_count(N), N > 0.\n"
                   "test_marked_cup(X) :- rdf_has(X, rdf:type, knowrob:'Cup'),\n"
                   "    rdf_has(X, rdfs:label, _).\n"}};
  return e;
}

class ExtensionTest : public ::testing::Test {
 protected:
  void TearDown() override { (void)UnregisterExtension(kName); }
};

TEST_F(ExtensionTest, KbOpenedAfterRegistrationAnswersThroughBoth) {
  ASSERT_TRUE(RegisterExtension(TestExtension()).ok());
  auto kb = KnowledgeBase::OpenMemory();
  ASSERT_TRUE(kb.ok()) << kb.status();
  auto has = (*kb)->AskAll("test_has_triples");
  ASSERT_TRUE(has.ok()) << has.status();
  EXPECT_EQ(has->size(), 1u);  // the T-box is there
  auto mark = (*kb)->AskAll("test_mark('http://example.org/c1'), test_marked_cup(X)");
  ASSERT_TRUE(mark.ok()) << mark.status();
  ASSERT_EQ(mark->size(), 1u);
  EXPECT_EQ(mark->front().bindings.at(0).value.text, "http://example.org/c1");
  // The write is durable in the KB, visible to later queries.
  auto later = (*kb)->AskAll("test_marked_cup(X)");
  ASSERT_TRUE(later.ok()) << later.status();
  EXPECT_EQ(later->size(), 1u);
}

TEST_F(ExtensionTest, KbOpenedWithoutItDoesNotKnowIt) {
  auto plain = KnowledgeBase::OpenMemory();
  ASSERT_TRUE(plain.ok()) << plain.status();
  auto r = (*plain)->AskAll("test_has_triples");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("existence_error"), std::string::npos) << r.status();
  // Registered later: the KB opened before keeps what it had.
  ASSERT_TRUE(RegisterExtension(TestExtension()).ok());
  EXPECT_FALSE((*plain)->AskAll("test_triple_count(_)").ok());
  ASSERT_TRUE(UnregisterExtension(kName).ok());
  auto after = KnowledgeBase::OpenMemory();
  ASSERT_TRUE(after.ok());
  EXPECT_FALSE((*after)->AskAll("test_triple_count(_)").ok());
}

TEST_F(ExtensionTest, RegistryRefusesDuplicatesAndBadRules) {
  ASSERT_TRUE(RegisterExtension(TestExtension()).ok());
  EXPECT_EQ(RegisterExtension(TestExtension()).code(), StatusCode::kAlreadyExists);
  EXPECT_EQ(RegisteredExtensions(), std::vector<std::string>{kName});
  ASSERT_TRUE(UnregisterExtension(kName).ok());
  EXPECT_EQ(UnregisterExtension(kName).code(), StatusCode::kNotFound);
  Extension bad;
  bad.name = kName;
  bad.rule_files = {{"bad.pl", ":- throw(broken).\n"}};
  ASSERT_TRUE(RegisterExtension(bad).ok());
  auto kb = KnowledgeBase::OpenMemory();
  ASSERT_FALSE(kb.ok());
  EXPECT_NE(kb.status().message().find("bad.pl"), std::string::npos) << kb.status();
  EXPECT_FALSE(RegisterExtension(Extension{}).ok());
}

}  // namespace
}  // namespace somkb::reason
