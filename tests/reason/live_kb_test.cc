// SPDX-License-Identifier: BSD-3-Clause
//
// Issue 12 through the KnowledgeBase API: after each tell or forget of a
// random sequence, the queries of a live KB (whose derived state is kept up
// to date commit by commit) answer as a KB opened afresh on the same triples;
// a new subclass takes effect at the next ask.
#include <gtest/gtest.h>

#include <map>
#include <random>
#include <string>
#include <vector>

#include "somkb/reason/knowledge_base.h"
#include "somkb/som/vocabulary.h"
#include "somkb/store/snapshot.h"

namespace somkb::reason {
namespace {

std::string Kr(const std::string& local) { return std::string(som::vocab::kKnowrob) + local; }

std::unique_ptr<KnowledgeBase> Open(const KbOptions& options = {}) {
  auto kb = KnowledgeBase::OpenMemory(options);
  EXPECT_TRUE(kb.ok()) << kb.status().ToString();
  return std::move(kb).value();
}

// The solutions of `goal`, one text per solution.
std::vector<std::string> Answers(const KnowledgeBase& kb, const std::string& goal) {
  auto r = kb.AskAll(goal);
  EXPECT_TRUE(r.ok()) << goal << ": " << r.status().ToString();
  std::vector<std::string> out;
  if (r.ok()) {
    for (const Solution& s : *r) out.push_back(s.ToText());
  }
  return out;
}

// A KB opened afresh on every triple of `kb`, in the same graphs.
std::unique_ptr<KnowledgeBase> Rebuilt(KnowledgeBase& kb) {
  KbOptions o;
  o.load_ontology = false;  // graph T comes along with the rest
  auto fresh = Open(o);
  const store::Snapshot snap = kb.store().GetSnapshot();
  std::map<std::string, std::vector<Triple>> by_graph;
  snap.Scan(store::QuadPattern{}, [&](const store::Quad& q) {
    by_graph[std::string(snap.Get(q.g).value)].push_back(
        {snap.Get(q.s).ToTerm(), snap.Get(q.p).ToTerm(), snap.Get(q.o).ToTerm()});
    return true;
  });
  for (const auto& [graph, triples] : by_graph) EXPECT_TRUE(fresh->Tell(triples, graph).ok());
  return fresh;
}

std::array<double, 16> Pose(double x, double y, double z) {
  return {1, 0, 0, x, 0, 1, 0, y, 0, 0, 1, z, 0, 0, 0, 1};
}

TEST(LiveKbTest, AnswersAsARebuiltKbAfterEveryTellAndForget) {
  auto kb = Open();
  std::mt19937 rng(5);
  constexpr int kObjects = 16;
  std::vector<std::string> objects;
  auto place = [&] {
    return Pose(static_cast<double>(rng() % 3) * 0.4 + 0.01 * (rng() % 5),
                static_cast<double>(rng() % 2) * 0.4, 0.05 * (rng() % 3));
  };
  for (int i = 0; i < kObjects; ++i) {
    objects.push_back(Kr("LiveThing" + std::to_string(i)));
    const double s = i % 4 == 0 ? 0.6 : 0.1;
    ASSERT_TRUE(kb->Record([&](som::Writer& w) {
                    return w.Dimensions(objects.back(), s, s, s * 0.7);
                  }).ok());
    ASSERT_TRUE(kb->Perceive(objects.back(), place(), 1000 + i).ok());
  }
  const std::vector<std::string> times = {"1000.5", "1008.5", "now"};
  auto queries = [&] {
    std::vector<std::string> q;
    for (const std::string& t : times) {
      q.push_back("findall(O-D, object_detection(O, " + t + ", D), L0), sort(L0, L)");
      q.push_back("findall(X-Y, holds(in_ContGeneric(X, Y), " + t + "), L0), sort(L0, L)");
      q.push_back("findall(X-Y, holds(on_Physical(X, Y), " + t + "), L0), sort(L0, L)");
      q.push_back("findall(O-P, (object_detection(O, " + t + ", _), object_pose_at_time(O, " + t +
                  ", P)), L0), sort(L0, L)");
    }
    q.push_back("findall(B, holds(in_ContGeneric('" + objects[1] + "', B)), L0), sort(L0, L)");
    q.push_back(
        "findall(O-W, (object_detection(O, now, _), object_extents(O, _, W, _)), L0), "
        "sort(L0, L)");
    return q;
  };
  double newest = 1000 + kObjects;
  std::vector<std::string> perceptions;
  for (int step = 0; step < 14; ++step) {
    // Ask first, so that the live KB has derived state to carry forward.
    for (const std::string& q : queries()) Answers(*kb, q);
    const std::string& obj = objects[rng() % kObjects];
    switch (step % 4) {
      case 0:
      case 1: {
        auto p = kb->Perceive(obj, place(), step % 4 == 0 ? (newest += 1) : 1000.25 + rng() % 10);
        ASSERT_TRUE(p.ok()) << p.status().ToString();
        perceptions.push_back(*p);
        break;
      }
      case 2: {  // forget the newest perception told here
        ASSERT_FALSE(perceptions.empty());
        auto n = kb->Forget(store::Term::Iri(perceptions.back()), std::nullopt, std::nullopt);
        ASSERT_TRUE(n.ok());
        EXPECT_GT(*n, 0u);
        perceptions.pop_back();
        break;
      }
      case 3: {  // new width
        ASSERT_TRUE(kb->Forget(store::Term::Iri(obj),
                               store::Term::Iri(std::string(som::vocab::kWidthOfObject)),
                               std::nullopt)
                        .ok());
        ASSERT_TRUE(kb->Tell({{store::Term::Iri(obj),
                               store::Term::Iri(std::string(som::vocab::kWidthOfObject)),
                               store::Term::Double(0.05 + 0.1 * (rng() % 8))}},
                             "S")
                        .ok());
        break;
      }
    }
    auto fresh = Rebuilt(*kb);
    for (const std::string& q : queries()) {
      EXPECT_EQ(Answers(*kb, q), Answers(*fresh, q)) << "step " << step << ": " << q;
    }
  }
}

TEST(LiveKbTest, NewSubclassTakesEffectAtTheNextAsk) {
  auto kb = Open();
  ASSERT_TRUE(kb->Perceive(Kr("LiveMug1"), Pose(0, 0, 0), 1000).ok());
  // The derived state exists (schema, perceptions, the live world) before the change.
  EXPECT_EQ(Answers(*kb, "holds(in_ContGeneric(knowrob:'LiveMug1', B))").size(), 0u);
  const std::string sub = "rdfs_subclass_of(knowrob:'LiveMug', knowrob:'Container')";
  EXPECT_TRUE(Answers(*kb, sub).empty());
  ASSERT_TRUE(kb->Tell({{store::Term::Iri(Kr("LiveMug1")),
                         store::Term::Iri(std::string(som::vocab::kRdfType)),
                         store::Term::Iri(Kr("LiveMug"))}})
                  .ok());
  const std::string ind = "rdfs_individual_of(knowrob:'LiveMug1', knowrob:'Container')";
  EXPECT_TRUE(Answers(*kb, ind).empty());
  ASSERT_TRUE(kb->Tell({{store::Term::Iri(Kr("LiveMug")),
                         store::Term::Iri("http://www.w3.org/2000/01/rdf-schema#subClassOf"),
                         store::Term::Iri(Kr("Container"))}},
                       "T")
                  .ok());
  EXPECT_EQ(Answers(*kb, sub).size(), 1u);
  EXPECT_EQ(Answers(*kb, ind).size(), 1u);
  ASSERT_TRUE(
      kb->Forget(store::Term::Iri(Kr("LiveMug")), std::nullopt, store::Term::Iri(Kr("Container")))
          .ok());
  EXPECT_TRUE(Answers(*kb, sub).empty());
  EXPECT_TRUE(Answers(*kb, ind).empty());
}

TEST(LiveKbTest, AllPairsAgreeWithEveryPairAskedAloneAfterTellsAndForgets) {
  // All pairs come from a vector kept per world state (its atoms made once):
  // asked twice between two changes, and after each change, they must be
  // exactly the pairs that hold when each pair is asked with both bound.
  auto kb = Open();
  std::mt19937 rng(11);
  constexpr int kObjects = 12;
  std::vector<std::string> objects;
  auto place = [&] {
    return Pose(static_cast<double>(rng() % 2) * 0.3 + 0.01 * (rng() % 4), 0.02 * (rng() % 3),
                0.04 * (rng() % 3));
  };
  for (int i = 0; i < kObjects; ++i) {
    objects.push_back(Kr("PairThing" + std::to_string(i)));
    const double s = i % 3 == 0 ? 0.5 : 0.08;
    ASSERT_TRUE(kb->Record([&](som::Writer& w) {
                    return w.Dimensions(objects.back(), s, s, s * 0.8);
                  }).ok());
    ASSERT_TRUE(kb->Perceive(objects.back(), place(), 1000 + i).ok());
  }
  std::vector<std::string> perceptions;
  double newest = 1000 + kObjects;
  size_t pairs_seen = 0;
  for (int step = 0; step < 12; ++step) {
    for (const std::string rel : {"in_ContGeneric", "on_Physical"}) {
      for (const std::string t : {"now", "1005.5"}) {
        const std::string all =
            "findall(X-Y, holds(" + rel + "(X, Y), " + t + "), L0), msort(L0, L)";
        const std::string alone = "findall(X-Y, (object_detection(X, " + t +
                                  ", _), object_detection(Y, " + t + ", _), X \\== Y, holds(" +
                                  rel + "(X, Y), " + t + ")), L0), msort(L0, L)";
        const std::vector<std::string> first = Answers(*kb, all);
        EXPECT_EQ(Answers(*kb, all), first) << "step " << step << ": " << all;
        EXPECT_EQ(first, Answers(*kb, alone)) << "step " << step << ": " << all;
        if (!first.empty() && first[0] != "L = []") ++pairs_seen;
      }
    }
    // Each object's containers, one side bound, agree too.
    const std::string& probe = objects[rng() % kObjects];
    EXPECT_EQ(
        Answers(*kb, "findall(B, holds(in_ContGeneric('" + probe + "', B)), L0), msort(L0, L)"),
        Answers(*kb, "findall(B, (object_detection(B, now, _), holds(in_ContGeneric('" + probe +
                         "', B))), L0), msort(L0, L)"))
        << "step " << step;
    const std::string& obj = objects[rng() % kObjects];
    if (step % 3 == 2 && !perceptions.empty()) {
      auto n = kb->Forget(store::Term::Iri(perceptions.back()), std::nullopt, std::nullopt);
      ASSERT_TRUE(n.ok());
      perceptions.pop_back();
    } else {
      auto p = kb->Perceive(obj, place(), step % 3 == 1 ? 1000.25 + rng() % 8 : (newest += 1));
      ASSERT_TRUE(p.ok()) << p.status().ToString();
      perceptions.push_back(*p);
    }
  }
  EXPECT_GT(pairs_seen, 20u) << "the boxes must stand in the relations for the test to mean much";
}

}  // namespace
}  // namespace somkb::reason
