// SPDX-License-Identifier: BSD-3-Clause
#include "somkb/store/triple_store.h"

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <algorithm>
#include <atomic>
#include <fstream>
#include <random>
#include <set>
#include <thread>
#include <vector>

#include "store/test_util.h"

namespace somkb::store {
namespace {

using testing::Iri;
using testing::TempDir;

// The two kinds of store behind one API.
struct MemoryKind {
  static std::unique_ptr<TripleStore> Make(const TempDir&, const StoreOptions& o = {}) {
    return TripleStore::OpenMemory(o);
  }
};
struct SqliteKind {
  static std::unique_ptr<TripleStore> Make(const TempDir& dir, const StoreOptions& o = {}) {
    auto r = TripleStore::Open(dir.path() / "kb.db", o);
    EXPECT_TRUE(r.ok()) << r.status();
    return r.ok() ? std::move(r).value() : nullptr;
  }
};

template <typename T>
class TripleStoreTest : public ::testing::Test {
 protected:
  std::unique_ptr<TripleStore> Make(const StoreOptions& o = {}) { return T::Make(dir_, o); }
  TempDir dir_;
};

using StoreKinds = ::testing::Types<MemoryKind, SqliteKind>;
TYPED_TEST_SUITE(TripleStoreTest, StoreKinds);

const Term kA = Term::Iri(std::string(kAssertionGraph));
const Term kS = Term::Iri(std::string(kSpatialGraph));

// Dictionary records have a 4-byte header for IRIs and blank nodes and a
// 9-byte one for literals: every kind, empty and block-sized values, and a
// language tag come back exactly, also after a reopen.
TYPED_TEST(TripleStoreTest, EveryTermKindRoundTripsThroughTheDictionary) {
  const std::vector<Term> objects = {Iri("Cup67"),
                                     Term::Blank("b0"),
                                     Term::Literal(""),
                                     Term::Integer(-3),
                                     Term::Double(0.08),
                                     Term::LangLiteral("Tasse", "de-ch"),
                                     Term::Literal(std::string(2 << 20, 'x')),
                                     Term::Iri("http://example.org/" + std::string(3 << 20, 'y')),
                                     Term::Blank("b1")};
  auto check = [&](TripleStore* kb) {
    Snapshot s = kb->GetSnapshot();
    ASSERT_EQ(s.size(), objects.size());
    for (const Term& t : objects) {
      auto id = s.Lookup(t);
      ASSERT_TRUE(id.has_value()) << t.value.substr(0, 40);
      TermView v = s.Get(*id);
      EXPECT_EQ(v.kind, t.kind);
      EXPECT_EQ(v.value, t.value);
      EXPECT_EQ(v.datatype, t.datatype);
      EXPECT_EQ(v.language, t.language);
      EXPECT_EQ(s.Count(QuadPattern{kAny, kAny, *id, kAny}), 1u);
    }
  };
  {
    auto kb = this->Make();
    ASSERT_TRUE(kb);
    WriteBatch b;
    for (const Term& t : objects) b.Add(Term::Blank("s"), Iri("p"), t, kA);
    ASSERT_TRUE(kb->Commit(b).ok());
    check(kb.get());
  }
  if (std::is_same_v<TypeParam, SqliteKind>) {
    auto kb = this->Make();
    ASSERT_TRUE(kb);
    check(kb.get());
  }
}

// A reader whose derived state lags several commits behind (writers publish
// out of turn) steps from its version to the newest over every delta in
// between, oldest first; past the last kKeptDeltas the store does not know.
TYPED_TEST(TripleStoreTest, DeltasSinceAnEarlierVersionChainEveryCommit) {
  auto kb = this->Make();
  ASSERT_TRUE(kb);
  const std::uint64_t v0 = kb->GetSnapshot().version();
  const int n = static_cast<int>(Snapshot::kKeptDeltas) + 6;
  for (int i = 0; i < n; ++i) {
    WriteBatch b;
    b.Add(Iri("s" + std::to_string(i)), Iri("p"), Iri("o"), kA);
    if (i > 0) b.Remove(Iri("s" + std::to_string(i - 1)), Iri("p"), Iri("o"), kA);
    ASSERT_TRUE(kb->Commit(b).ok());
  }
  const Snapshot snap = kb->GetSnapshot();
  const std::uint64_t v = snap.version();
  ASSERT_EQ(v, v0 + static_cast<std::uint64_t>(n));
  std::vector<const CommitDelta*> d;
  ASSERT_TRUE(snap.DeltasSince(v, &d));
  EXPECT_TRUE(d.empty());
  ASSERT_TRUE(snap.DeltasSince(v - 1, &d));
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0], snap.delta());
  for (std::uint64_t lag : {std::uint64_t{3}, std::uint64_t{Snapshot::kKeptDeltas}}) {
    ASSERT_TRUE(snap.DeltasSince(v - lag, &d)) << lag;
    ASSERT_EQ(d.size(), lag);
    for (std::size_t i = 0; i < d.size(); ++i) {
      EXPECT_EQ(d[i]->base_version, v - lag + i) << lag;
      EXPECT_EQ(d[i]->version, v - lag + i + 1) << lag;
      // Commit k (1-based from v0) added s(k-1).
      const int k = static_cast<int>(d[i]->version - v0);
      ASSERT_EQ(d[i]->added.size(), 1u);
      EXPECT_EQ(snap.Get(d[i]->added[0].s).value, Iri("s" + std::to_string(k - 1)).value);
    }
  }
  EXPECT_FALSE(snap.DeltasSince(v - Snapshot::kKeptDeltas - 2, &d));
  EXPECT_TRUE(d.empty());
  EXPECT_FALSE(snap.DeltasSince(v + 1, &d));
  // A commit too big to keep breaks the chain: nothing before it is offered.
  StoreOptions small;
  small.max_delta_quads = 2;
  auto other = TripleStore::OpenMemory(small);
  WriteBatch big, one, two;
  for (int i = 0; i < 3; ++i) big.Add(Iri("b" + std::to_string(i)), Iri("p"), Iri("o"), kA);
  one.Add(Iri("one"), Iri("p"), Iri("o"), kA);
  two.Add(Iri("two"), Iri("p"), Iri("o"), kA);
  ASSERT_TRUE(other->Commit(one).ok());
  ASSERT_TRUE(other->Commit(big).ok());
  ASSERT_TRUE(other->Commit(two).ok());
  const Snapshot o = other->GetSnapshot();
  EXPECT_TRUE(o.DeltasSince(o.version() - 1, &d));
  EXPECT_FALSE(o.DeltasSince(o.version() - 2, &d));
}

TYPED_TEST(TripleStoreTest, AddLookupAndScan) {
  auto kb = this->Make();
  ASSERT_TRUE(kb);
  WriteBatch b;
  b.Add(Iri("Cup67"), Term::Iri(std::string(vocab::kRdfType)), Iri("Cup"), kA);
  b.Add(Iri("Cup67"), Iri("widthOfObject"), Term::Double(0.08), kS);
  b.Add(Iri("Cup67"), Iri("widthOfObject"), Term::Double(0.08), kS);  // duplicate
  b.Add(Iri("Box1"), Term::Iri(std::string(vocab::kRdfType)), Iri("Box"), kA);
  ASSERT_TRUE(kb->Commit(b).ok());
  Snapshot s = kb->GetSnapshot();
  EXPECT_EQ(s.size(), 3u);
  auto cup = s.Lookup(Iri("Cup67"));
  auto width = s.Lookup(Iri("widthOfObject"));
  ASSERT_TRUE(cup && width);
  EXPECT_FALSE(s.Lookup(Iri("Nothing")));
  std::vector<Quad> got;
  s.Scan(QuadPattern{*cup, *width, kAny, kAny}, [&](const Quad& q) {
    got.push_back(q);
    return true;
  });
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(s.Get(got[0].o).value, "0.08");
  EXPECT_EQ(s.Get(got[0].o).datatype, vocab::kXsdDouble);
  EXPECT_EQ(s.Get(got[0].g).value, kSpatialGraph);
  EXPECT_EQ(s.Count(QuadPattern{*cup, kAny, kAny, kAny}), 2u);
  EXPECT_EQ(s.Count(QuadPattern{kAny, kAny, kAny, *s.Lookup(kA)}), 2u);
  EXPECT_EQ(s.Graphs().size(), 2u);
}

TYPED_TEST(TripleStoreTest, RemoveAndReAddInOneBatchAppliesInOrder) {
  auto kb = this->Make();
  ASSERT_TRUE(kb);
  WriteBatch b;
  b.Add(Iri("x"), Iri("p"), Iri("y"), kA);
  b.Remove(Iri("x"), Iri("p"), Iri("y"), kA);
  b.Add(Iri("x"), Iri("p"), Iri("z"), kA);
  ASSERT_TRUE(kb->Commit(b).ok());
  Snapshot s = kb->GetSnapshot();
  EXPECT_EQ(s.size(), 1u);
  auto x = s.Lookup(Iri("x")), p = s.Lookup(Iri("p")), y = s.Lookup(Iri("y"));
  ASSERT_TRUE(x && p && y);
  EXPECT_FALSE(s.Contains(Quad{*x, *p, *y, *s.Lookup(kA)}));
  WriteBatch r;
  r.Remove(Quad{*x, *p, *s.Lookup(Iri("z")), *s.Lookup(kA)});
  ASSERT_TRUE(kb->Commit(r).ok());
  EXPECT_EQ(kb->GetSnapshot().size(), 0u);
  EXPECT_TRUE(kb->GetSnapshot().Graphs().empty());
}

TYPED_TEST(TripleStoreTest, RejectsBadQuadsAndLeavesStoreUnchanged) {
  auto kb = this->Make();
  ASSERT_TRUE(kb);
  WriteBatch ok;
  ok.Add(Iri("a"), Iri("p"), Iri("b"), kA);
  ASSERT_TRUE(kb->Commit(ok).ok());
  WriteBatch bad;
  bad.Add(Iri("c"), Iri("p"), Iri("d"), kA);
  bad.Add(Term::Literal("lit"), Iri("p"), Iri("d"), kA);
  Status st = kb->Commit(bad);
  EXPECT_EQ(st.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(st.message().find("operation 2"), std::string::npos) << st;
  WriteBatch bad_id;
  bad_id.Add(Quad{1, 2, 999999, 1});
  EXPECT_EQ(kb->Commit(bad_id).code(), StatusCode::kInvalidArgument);
  WriteBatch huge;
  huge.Add(Iri("e"), Iri("p"), Term::Literal(std::string((16u << 20) + 1, 'x')), kA);
  Status too_big = kb->Commit(huge);
  EXPECT_EQ(too_big.code(), StatusCode::kInvalidArgument) << too_big;
  EXPECT_NE(too_big.message().find("16 MiB"), std::string::npos) << too_big;
  WriteBatch reserved;
  reserved.PutMeta("somkb.commit_seq", "7");
  EXPECT_EQ(kb->Commit(reserved).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(kb->GetSnapshot().size(), 1u);
  EXPECT_EQ(kb->GetSnapshot().version(), 1u);
}

TYPED_TEST(TripleStoreTest, RuleSourcesAndMetaAreTransactional) {
  auto kb = this->Make();
  ASSERT_TRUE(kb);
  WriteBatch b;
  b.PutRuleSource("kb/spatial.pl", "in(X,Y) :- inside(X,Y).\n");
  b.PutRuleSource("kb/objects.pl", "cup(c1).\n");
  b.PutMeta("map.name", "kitchen");
  ASSERT_TRUE(kb->Commit(b).ok());
  Snapshot before = kb->GetSnapshot();
  WriteBatch c;
  c.RemoveRuleSource("kb/objects.pl");
  c.PutRuleSource("kb/spatial.pl", "v2");
  ASSERT_TRUE(kb->Commit(c).ok());
  Snapshot after = kb->GetSnapshot();
  EXPECT_EQ(before.RuleSourceNames(), (std::vector<std::string>{"kb/objects.pl", "kb/spatial.pl"}));
  EXPECT_EQ(*before.RuleSource("kb/spatial.pl"), "in(X,Y) :- inside(X,Y).\n");
  EXPECT_EQ(after.RuleSourceNames(), (std::vector<std::string>{"kb/spatial.pl"}));
  EXPECT_EQ(*after.RuleSource("kb/spatial.pl"), "v2");
  EXPECT_FALSE(after.RuleSource("kb/objects.pl"));
  EXPECT_EQ(*after.Meta("map.name"), "kitchen");
}

// A brute-force reference: every binding pattern must agree with it.
using RefSet = std::set<std::tuple<TermId, TermId, TermId, TermId>>;

void ExpectAgrees(const Snapshot& s,
                  const RefSet& ref,
                  const std::vector<TermId>& terms,
                  const std::vector<TermId>& graphs,
                  std::mt19937* rng) {
  ASSERT_EQ(s.size(), ref.size());
  for (int mask = 0; mask < 16; ++mask) {
    for (int trial = 0; trial < 6; ++trial) {
      QuadPattern q;
      auto pick = [&](const std::vector<TermId>& from) { return from[(*rng)() % from.size()]; };
      if (mask & 1) q.s = pick(terms);
      if (mask & 2) q.p = pick(terms);
      if (mask & 4) q.o = pick(terms);
      if (mask & 8) q.g = pick(graphs);
      std::vector<Quad> want;
      for (const auto& [g, a, b, c] : ref) {
        Quad quad{a, b, c, g};
        if (q.Matches(quad)) want.push_back(quad);
      }
      std::vector<Quad> got;
      s.Scan(q, [&](const Quad& x) {
        got.push_back(x);
        return true;
      });
      std::vector<Quad> pulled;
      QuadCursor cur = s.Match(q);
      for (Quad x; cur.Next(&x);) pulled.push_back(x);
      std::sort(want.begin(), want.end());
      std::sort(got.begin(), got.end());
      std::sort(pulled.begin(), pulled.end());
      ASSERT_EQ(got, want) << "pattern mask " << mask;
      ASSERT_EQ(pulled, want) << "pattern mask " << mask;
      ASSERT_EQ(s.Count(q), want.size()) << "pattern mask " << mask;
    }
  }
}

TYPED_TEST(TripleStoreTest, EveryBindingPatternAgreesWithBruteForce) {
  for (int max_deltas : {1, 3, 8}) {
    TempDir dir;
    StoreOptions o;
    o.max_deltas = max_deltas;
    auto kb = TypeParam::Make(dir, o);
    ASSERT_TRUE(kb);
    std::mt19937 rng(1234 + static_cast<unsigned>(max_deltas));
    RefSet ref;
    std::vector<Term> terms, graphs;
    for (int i = 0; i < 12; ++i) terms.push_back(Iri("t" + std::to_string(i)));
    for (int i = 0; i < 3; ++i) graphs.push_back(Iri("g" + std::to_string(i)));
    // Mostly small commits (deltas and tombstones), now and then a big one (merges).
    for (int round = 0; round < 30; ++round) {
      WriteBatch b;
      int n = round % 7 == 0 ? 300 : 12;
      std::vector<std::tuple<int, int, int, int, bool>> ops;
      for (int i = 0; i < n; ++i) {
        int s = static_cast<int>(rng() % 12), p = static_cast<int>(rng() % 12),
            ob = static_cast<int>(rng() % 12), g = static_cast<int>(rng() % 3);
        bool add = rng() % 3 != 0;
        ops.emplace_back(s, p, ob, g, add);
        if (add)
          b.Add(terms[s], terms[p], terms[ob], graphs[g]);
        else
          b.Remove(terms[s], terms[p], terms[ob], graphs[g]);
      }
      ASSERT_TRUE(kb->Commit(b).ok());
      Snapshot snap = kb->GetSnapshot();
      auto id = [&](const Term& t) { return snap.Lookup(t).value_or(kAny); };
      for (const auto& [s, p, ob, g, add] : ops) {
        if (id(terms[s]) == kAny) continue;  // only removals mentioned it so far
        auto key = std::make_tuple(id(graphs[g]), id(terms[s]), id(terms[p]), id(terms[ob]));
        if (add)
          ref.insert(key);
        else
          ref.erase(key);
      }
      std::vector<TermId> tids, gids;
      for (const auto& t : terms)
        if (auto x = snap.Lookup(t)) tids.push_back(*x);
      for (const auto& g : graphs)
        if (auto x = snap.Lookup(g)) gids.push_back(*x);
      if (tids.empty() || gids.empty()) continue;
      ExpectAgrees(snap, ref, tids, gids, &rng);
    }
  }
}

TYPED_TEST(TripleStoreTest, SnapshotStaysUnchangedUnderConcurrentWriter) {
  auto kb = this->Make();
  ASSERT_TRUE(kb);
  // Each batch adds 10 triples of one "generation"; a reader must always see
  // whole generations, and an old snapshot must never change.
  auto batch_for = [](int gen) {
    WriteBatch b;
    for (int i = 0; i < 10; ++i)
      b.Add(Iri("gen" + std::to_string(gen)), Iri("p" + std::to_string(i)), Term::Integer(gen), kA);
    if (gen >= 2)
      b.Remove(Iri("gen" + std::to_string(gen - 2)), Iri("p0"), Term::Integer(gen - 2), kA);
    return b;
  };
  ASSERT_TRUE(kb->Commit(batch_for(0)).ok());
  Snapshot first = kb->GetSnapshot();
  const int kGenerations = std::is_same_v<TypeParam, SqliteKind> ? 60 : 400;
  std::atomic<bool> done{false};
  std::atomic<int> torn{0}, reads{0};
  std::thread writer([&] {
    for (int g = 1; g < kGenerations; ++g) ASSERT_TRUE(kb->Commit(batch_for(g)).ok());
    done = true;
  });
  std::vector<std::thread> readers;
  for (int r = 0; r < 2; ++r) {
    readers.emplace_back([&] {
      // do-while: on a loaded machine the in-memory writer can finish before
      // a reader is first scheduled; every reader still checks one snapshot.
      do {
        Snapshot s = kb->GetSnapshot();
        // size = 10 per generation minus one removal per generation >= 2.
        std::uint64_t gens = s.version();
        std::uint64_t want = gens * 10 - (gens >= 3 ? gens - 2 : 0);
        std::uint64_t counted = 0;
        s.Scan(QuadPattern{}, [&](const Quad&) {
          ++counted;
          return true;
        });
        if (s.size() != want || counted != want) ++torn;
        ++reads;
      } while (!done);
    });
  }
  writer.join();
  for (auto& t : readers) t.join();
  EXPECT_EQ(torn.load(), 0);
  EXPECT_GT(reads.load(), 0);
  EXPECT_EQ(first.size(), 10u);
  std::uint64_t n = 0;
  first.Scan(QuadPattern{}, [&](const Quad&) {
    ++n;
    return true;
  });
  EXPECT_EQ(n, 10u);
  EXPECT_EQ(kb->GetSnapshot().size(),
            static_cast<std::uint64_t>(kGenerations * 10 - (kGenerations - 2)));
}

// Durable-only behaviour.
class SqliteStoreTest : public ::testing::Test {
 protected:
  TempDir dir_;
  std::filesystem::path db() const { return dir_.path() / "kb.db"; }
};

TEST_F(SqliteStoreTest, ReopenKeepsEverything) {
  {
    auto kb = TripleStore::Open(db());
    ASSERT_TRUE(kb.ok()) << kb.status();
    WriteBatch b;
    b.Add(Iri("Cup67"), Iri("label"), Term::LangLiteral("Tasse", "de"), kA);
    b.Add(Iri("Cup67"), Iri("width"), Term::Literal("8", "http://qudt.org/vocab/unit#Centimeter"),
          kS);
    b.Add(Term::Blank("n1"), Iri("nul"), Term::Literal(std::string("a\0b", 3)), kA);
    b.PutRuleSource("r.pl", "a.");
    b.PutMeta("k", "v");
    ASSERT_TRUE((*kb)->Commit(b).ok());
    WriteBatch r;
    r.Remove(Iri("Cup67"), Iri("label"), Term::LangLiteral("Tasse", "de"), kA);
    r.Add(Iri("Cup67"), Iri("label"), Term::LangLiteral("cup", "en"), kA);
    ASSERT_TRUE((*kb)->Commit(r).ok());
  }
  auto kb = TripleStore::Open(db());
  ASSERT_TRUE(kb.ok()) << kb.status();
  Snapshot s = (*kb)->GetSnapshot();
  EXPECT_EQ(s.size(), 3u);
  EXPECT_EQ(s.version(), 2u);
  auto w = s.Lookup(Term::Literal("8", "http://qudt.org/vocab/unit#Centimeter"));
  ASSERT_TRUE(w);
  EXPECT_EQ(s.Get(*w).datatype, "http://qudt.org/vocab/unit#Centimeter");
  EXPECT_TRUE(s.Lookup(Term::Literal(std::string("a\0b", 3))));
  EXPECT_TRUE(
      s.Contains(Quad{*s.Lookup(Iri("Cup67")), *s.Lookup(Iri("label")),
                      *s.Lookup(Term::LangLiteral("cup", "en")), *s.LookupIri(kAssertionGraph)}));
  EXPECT_EQ(*s.RuleSource("r.pl"), "a.");
  EXPECT_EQ(*s.Meta("k"), "v");
  StoreStats st = (*kb)->Stats();
  EXPECT_EQ(st.quads, 3u);
  EXPECT_GT(st.file_bytes, 0u);
  EXPECT_EQ(st.per_graph.at(std::string(kSpatialGraph)), 1u);
}

// A file of schema version 1 (before typed strings) still reads, read-only
// as it is, and becomes version 2 once opened for writing.
TEST_F(SqliteStoreTest, VersionOneFileReadsAndIsUpgradedForWriting) {
  {
    auto kb = TripleStore::Open(db());
    ASSERT_TRUE(kb.ok()) << kb.status();
    WriteBatch b;
    b.Add(Iri("Cup67"), Iri("label"), Term::Literal("cup"), kA);
    ASSERT_TRUE((*kb)->Commit(b).ok());
  }
  auto version = [&]() {
    sqlite3* h = nullptr;
    std::string v;
    if (sqlite3_open_v2(db().c_str(), &h, SQLITE_OPEN_READONLY, nullptr) == SQLITE_OK) {
      sqlite3_exec(
          h, "SELECT value FROM meta WHERE key='somkb.schema_version'",
          [](void* out, int, char** vals, char**) {
            *static_cast<std::string*>(out) = vals[0] ? vals[0] : "";
            return 0;
          },
          &v, nullptr);
    }
    sqlite3_close(h);
    return v;
  };
  EXPECT_EQ(version(), "2");
  {
    sqlite3* h = nullptr;
    ASSERT_EQ(sqlite3_open(db().c_str(), &h), SQLITE_OK);
    ASSERT_EQ(sqlite3_exec(h, "UPDATE meta SET value='1' WHERE key='somkb.schema_version'", nullptr,
                           nullptr, nullptr),
              SQLITE_OK);
    sqlite3_close(h);
  }
  StoreOptions ro;
  ro.read_only = true;
  {
    auto kb = TripleStore::Open(db(), ro);
    ASSERT_TRUE(kb.ok()) << kb.status();
    EXPECT_EQ((*kb)->GetSnapshot().size(), 1u);
  }
  EXPECT_EQ(version(), "1");
  {
    auto kb = TripleStore::Open(db());
    ASSERT_TRUE(kb.ok()) << kb.status();
    EXPECT_TRUE((*kb)->GetSnapshot().Lookup(Term::Literal("cup")));
  }
  EXPECT_EQ(version(), "2");
}

TEST_F(SqliteStoreTest, NotADatabaseIsACorruptionError) {
  {
    std::ofstream f(db(), std::ios::binary);
    for (int i = 0; i < 4096; ++i) f.put(static_cast<char>(i * 7));
  }
  auto kb = TripleStore::Open(db());
  ASSERT_FALSE(kb.ok());
  EXPECT_EQ(kb.status().code(), StatusCode::kCorruption) << kb.status();
  EXPECT_NE(kb.status().message().find("kb.db"), std::string::npos);
}

TEST_F(SqliteStoreTest, MissingDirectoryIsAnIOError) {
  auto kb = TripleStore::Open(dir_.path() / "no" / "such" / "kb.db");
  ASSERT_FALSE(kb.ok());
  EXPECT_EQ(kb.status().code(), StatusCode::kIOError) << kb.status();
}

TEST_F(SqliteStoreTest, ReadOnlyRejectsCommits) {
  { ASSERT_TRUE(TripleStore::Open(db()).ok()); }
  StoreOptions o;
  o.read_only = true;
  auto kb = TripleStore::Open(db(), o);
  ASSERT_TRUE(kb.ok()) << kb.status();
  WriteBatch b;
  b.Add(Iri("a"), Iri("p"), Iri("b"), kA);
  EXPECT_EQ((*kb)->Commit(b).code(), StatusCode::kFailedPrecondition);
}

TEST_F(SqliteStoreTest, SecondWriterIsDetected) {
  auto one = TripleStore::Open(db());
  auto two = TripleStore::Open(db());
  ASSERT_TRUE(one.ok() && two.ok());
  WriteBatch b;
  b.Add(Iri("a"), Iri("p"), Iri("b"), kA);
  ASSERT_TRUE((*one)->Commit(b).ok());
  WriteBatch c;
  c.Add(Iri("c"), Iri("p"), Iri("d"), kA);
  Status st = (*two)->Commit(c);
  EXPECT_EQ(st.code(), StatusCode::kFailedPrecondition) << st;
  auto three = TripleStore::Open(db());
  ASSERT_TRUE(three.ok());
  EXPECT_EQ((*three)->GetSnapshot().size(), 1u);
}

}  // namespace
}  // namespace somkb::store
