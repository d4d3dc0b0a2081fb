// SPDX-License-Identifier: BSD-3-Clause
//
// Issue 12: the derived state of each commit, made incrementally from the
// previous version (Derived::Next), equals the derived state rebuilt from
// scratch on the same snapshot, after every step of a random sequence of
// perceptions, forgotten perceptions, changed poses, dimensions, touch
// perceptions, units and subclass edges; and the live world state keeps
// answering through its overlay (and after its rebuilds).
#include "reason/kb_internal.h"
// (first: <signal.h>, which gtest pulls in, defines si_value, a name units.h uses)
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "somkb/som/vocabulary.h"
#include "somkb/som/writer.h"
#include "somkb/store/triple_store.h"

namespace somkb::reason::internal {
namespace {

using geometry::Relation;
using geometry::Semantics;
using geometry::WorldState;
namespace vocab = som::vocab;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kT0 = 1000;

std::string Kr(const std::string& local) { return std::string(vocab::kKnowrob) + local; }

store::Term Iri(std::string_view iri) { return store::Term::Iri(std::string(iri)); }

class LiveDerivedTest : public ::testing::Test {
 protected:
  void SetUp() override {
    store_ = store::TripleStore::OpenMemory();
    store::WriteBatch batch;
    const store::Term g = Iri(store::kTerminologyGraph);
    const store::Term sub = Iri("http://www.w3.org/2000/01/rdf-schema#subClassOf");
    for (int c = 1; c < kClasses; ++c) {
      batch.Add(Iri(Kr("Class" + std::to_string(c))), sub,
                Iri(Kr("Class" + std::to_string((c - 1) / 2))), g);
    }
    const store::Term mult = Iri("http://qudt.org/schema/qudt#conversionMultiplier");
    batch.Add(Iri("http://qudt.org/vocab/unit#Centimeter"), mult, store::Term::Double(0.01), g);
    ASSERT_TRUE(store_->Commit(batch).ok());
    current_ = std::make_shared<Derived>(store_->GetSnapshot());
    for (int i = 0; i < kObjects; ++i) {
      objects_.push_back(Kr("Thing" + std::to_string(i)));
      Write([&](som::Writer& w) {
        // Big and small boxes, so that containment and support both occur.
        const double s = i % 5 == 0 ? 1.0 : 0.1;
        return w.Dimensions(objects_.back(), s, s * 1.2, s * 0.8);
      });
      Perceive(i, kT0 + i);
    }
  }

  // Commits what `write` writes; checks the incremental step against a rebuild.
  void Write(const std::function<Status(som::Writer&)>& write) {
    const store::Snapshot snap = store_->GetSnapshot();
    SnapshotKbView view(snap);
    som::Writer writer(view);
    ASSERT_TRUE(write(writer).ok());
    store::WriteBatch batch;
    AddChanges(writer.Take(), snap, &batch);
    Commit(batch);
  }

  void Commit(const store::WriteBatch& batch) {
    ASSERT_TRUE(store_->Commit(batch).ok());
    if (skip_ > 0) {
      --skip_;  // current_ lags behind (another writer's publication is late)
      return;
    }
    const store::Snapshot snap = store_->GetSnapshot();
    std::shared_ptr<const Derived> next = Derived::Next(*current_, snap);
    ASSERT_NE(next, nullptr) << "the commit's delta was not usable";
    current_ = next;
    ++steps_;
  }

  void Perceive(int object, double time) {
    std::array<double, 16> pose{};
    pose[0] = pose[5] = pose[10] = pose[15] = 1;
    // Objects gather in a few places, so that relations hold between them.
    pose[3] = static_cast<double>(rng_() % 4) * 0.5 + Jitter();
    pose[7] = static_cast<double>(rng_() % 3) * 0.5 + Jitter();
    pose[11] = static_cast<double>(rng_() % 3) * 0.1;
    Write([&](som::Writer& w) { return w.Perception(objects_[object], pose, time).status(); });
  }

  double Jitter() { return static_cast<double>(rng_() % 1000) / 1000.0 * 0.05; }

  // Every perception IRI of the current state.
  std::vector<uint64_t> PerceptionIds() const {
    std::vector<uint64_t> out;
    current_->perceptions().timeline.ForEachObject([&](uint64_t, const std::vector<Detection>& ds) {
      for (const Detection& d : ds) out.push_back(d.perception);
    });
    return out;
  }

  // Uses the state as queries do: builds perceptions, the live worlds and
  // some past ones, so that the next step has caches to carry over.
  void Use(const Derived& d) {
    d.perceptions();
    for (Semantics sem : {Semantics::kOriented, Semantics::kKnowRobAabb}) {
      d.WorldAt(kInf, sem);
      d.WorldAt(kT0 + kObjects / 2.0, sem);
    }
  }

  static void ExpectSameWorld(const WorldState& a, const WorldState& b, const std::string& what) {
    std::vector<WorldState::Entry> ea = a.Entries(), eb = b.Entries();
    ASSERT_EQ(ea.size(), eb.size()) << what;
    ASSERT_EQ(a.size(), b.size()) << what;
    for (size_t i = 0; i < ea.size(); ++i) {
      ASSERT_EQ(ea[i].object, eb[i].object) << what;
      EXPECT_TRUE(ea[i].box.pose.matrix() == eb[i].box.pose.matrix()) << what;
      EXPECT_TRUE(ea[i].box.size == eb[i].box.size) << what;
    }
    for (int r = 0; r <= static_cast<int>(Relation::kInCenterOf); ++r) {
      const auto rel = static_cast<Relation>(r);
      std::vector<std::pair<uint64_t, uint64_t>> pa, pb;
      a.AllPairs(rel, &pa);
      b.AllPairs(rel, &pb);
      ASSERT_EQ(pa, pb) << what << " relation " << r;
      // Bound first or second argument, for a few objects.
      for (size_t i = 0; i < ea.size(); i += 11) {
        for (bool first : {true, false}) {
          std::vector<uint64_t> ra, rb;
          a.Related(rel, ea[i].object, first, &ra);
          b.Related(rel, ea[i].object, first, &rb);
          ASSERT_EQ(ra, rb) << what << " relation " << r << " object " << ea[i].object;
          for (uint64_t o : ra) {
            EXPECT_TRUE(first ? a.Holds(rel, ea[i].object, o) : a.Holds(rel, o, ea[i].object));
          }
        }
      }
    }
  }

  // The incremental state against a rebuild from the same snapshot.
  void ExpectSameAsRebuilt() {
    const Derived& live = *current_;
    const Derived fresh(store_->GetSnapshot());
    const auto& pl = live.perceptions();
    const auto& pf = fresh.perceptions();
    ASSERT_EQ(pl.timeline.object_count(), pf.timeline.object_count()) << "step " << steps_;
    ASSERT_EQ(pl.timeline.perception_count(), pf.timeline.perception_count());
    EXPECT_EQ(pl.timeline.LastStart(), pf.timeline.LastStart());
    pf.timeline.ForEachObject([&](uint64_t object, const std::vector<Detection>& df) {
      const std::vector<Detection>& dl = pl.timeline.Of(object);
      ASSERT_EQ(dl.size(), df.size()) << "object " << object << " step " << steps_;
      for (size_t i = 0; i < df.size(); ++i) {
        EXPECT_EQ(dl[i].start, df[i].start);
        EXPECT_EQ(dl[i].perception, df[i].perception);
        EXPECT_EQ(dl[i].pose, df[i].pose);
      }
      EXPECT_EQ(pl.touch_only.Find(object) != nullptr, pf.touch_only.Find(object) != nullptr);
    });
    ASSERT_EQ(pl.dims.size(), pf.dims.size());
    pf.dims.ForEach([&](uint64_t object, const Eigen::Vector3d& v) {
      const Eigen::Vector3d* l = pl.dims.Find(object);
      ASSERT_NE(l, nullptr);
      for (int i = 0; i < 3; ++i) {
        EXPECT_TRUE((*l)[i] == v[i] || (std::isnan((*l)[i]) && std::isnan(v[i])));
      }
    });
    // The times the world changes at, and between them.
    std::vector<double> times = {kT0 - 1, kT0 + 0.5, kT0 + kObjects / 2.0, kInf};
    for (double t = kT0 + 7; t < kT0 + kObjects + steps_; t += 41.5) times.push_back(t);
    for (double t : times) {
      EXPECT_EQ(pl.timeline.CanonicalTime(t), pf.timeline.CanonicalTime(t)) << t;
      for (Semantics sem : {Semantics::kOriented, Semantics::kKnowRobAabb}) {
        // KnowRob's boxes at two of the times: they share the code paths.
        if (sem == Semantics::kKnowRobAabb && t != kInf && t != kT0 + kObjects / 2.0) continue;
        ExpectSameWorld(*live.WorldAt(t, sem), *fresh.WorldAt(t, sem),
                        "step " + std::to_string(steps_) + " time " + std::to_string(t));
      }
    }
    for (int c = 0; c < kClasses + 2; ++c) {
      auto id = fresh.snapshot().LookupIri(Kr("Class" + std::to_string(c)));
      if (!id) continue;
      for (const auto* edges : {&live.sub_classes, &live.super_classes}) {
        const auto& other = edges == &live.sub_classes ? fresh.sub_classes : fresh.super_classes;
        std::vector<TermId> a = live.Down(*edges, *id), b = fresh.Down(other, *id);
        std::sort(a.begin(), a.end());
        std::sort(b.begin(), b.end());
        EXPECT_EQ(a, b) << "class " << c << " step " << steps_;
      }
    }
    for (std::string_view unit :
         {std::string_view("http://qudt.org/vocab/unit#Centimeter"), kInchIri}) {
      const UnitInfo* a = live.units.Find(unit);
      const UnitInfo* b = fresh.units.Find(unit);
      ASSERT_EQ(a == nullptr, b == nullptr) << unit;
      if (a != nullptr) {
        EXPECT_EQ(a->multiplier, b->multiplier);
      }
    }
  }

  static constexpr int kObjects = 60;
  static constexpr int kClasses = 9;
  static constexpr int kSteps = 100;
  static constexpr std::string_view kInchIri = "http://somkb.org/test#Inch";
  std::unique_ptr<store::TripleStore> store_;
  std::shared_ptr<const Derived> current_;
  std::vector<std::string> objects_;
  std::mt19937 rng_{7};
  int steps_ = 0;
  int skip_ = 0;  // commits to make before the next step of current_
};

TEST_F(LiveDerivedTest, EveryStepEqualsARebuild) {
  Use(*current_);
  ExpectSameAsRebuilt();
  const store::Term s_graph = Iri(store::kSpatialGraph);
  const store::Term t_graph = Iri(store::kTerminologyGraph);
  double newest = kT0 + kObjects;
  for (int step = 0; step < kSteps && !HasFatalFailure(); ++step) {
    Use(*current_);
    const store::Snapshot snap = store_->GetSnapshot();
    const int object = static_cast<int>(rng_() % kObjects);
    switch (rng_() % 9) {
      case 0:
      case 1:
      case 2:  // a new perception, now
        Perceive(object, newest += 1);
        break;
      case 3:  // a perception in the past, between existing ones
        Perceive(object, kT0 + static_cast<double>(rng_() % kObjects) + 0.25);
        break;
      case 4: {  // forget one perception
        std::vector<uint64_t> ps = PerceptionIds();
        store::WriteBatch batch;
        snap.Scan(store::QuadPattern{.s = static_cast<TermId>(ps[rng_() % ps.size()])},
                  [&](const store::Quad& q) {
                    batch.Remove(q);
                    return true;
                  });
        Commit(batch);
        break;
      }
      case 5: {  // move a perception's matrix (one element changed)
        std::vector<uint64_t> ps = PerceptionIds();
        auto at = snap.LookupIri(vocab::kEventOccursAt);
        auto m03 = snap.LookupIri(vocab::kMatrixElements[3]);
        ASSERT_TRUE(at && m03);
        store::WriteBatch batch;
        snap.Scan(store::QuadPattern{.s = static_cast<TermId>(ps[rng_() % ps.size()]), .p = *at},
                  [&](const store::Quad& q) {
                    snap.Scan(store::QuadPattern{.s = q.o, .p = *m03}, [&](const store::Quad& e) {
                      batch.Remove(e);
                      return true;
                    });
                    batch.Add(snap.Get(q.o).ToTerm(), Iri(vocab::kMatrixElements[3]),
                              store::Term::Double(Jitter() * 20), s_graph);
                    return true;
                  });
        Commit(batch);
        break;
      }
      case 6: {  // new dimensions, in centimetres or in a unit told just now
        store::WriteBatch batch;
        auto width = snap.LookupIri(vocab::kWidthOfObject);
        auto obj = snap.LookupIri(objects_[object]);
        ASSERT_TRUE(width && obj);
        snap.Scan(store::QuadPattern{.s = *obj, .p = *width}, [&](const store::Quad& q) {
          batch.Remove(q);
          return true;
        });
        const bool inch = rng_() % 3 == 0;
        if (inch) {
          batch.Add(Iri(kInchIri), Iri("http://qudt.org/schema/qudt#conversionMultiplier"),
                    store::Term::Double(0.0254 + 1e-4 * step), t_graph);
        }
        batch.Add(Iri(objects_[object]), Iri(vocab::kWidthOfObject),
                  store::Term::Literal(
                      std::to_string(5 + rng_() % 80),
                      inch ? std::string(kInchIri) : "http://qudt.org/vocab/unit#Centimeter"),
                  s_graph);
        Commit(batch);
        break;
      }
      case 7: {  // a perception becomes a touch (trajectory point)
        std::vector<uint64_t> ps = PerceptionIds();
        store::WriteBatch batch;
        batch.Add(snap.Get(static_cast<TermId>(ps[rng_() % ps.size()])).ToTerm(),
                  Iri(vocab::kRdfType), Iri(vocab::kTouchPerception), s_graph);
        Commit(batch);
        break;
      }
      case 8: {  // a subclass edge added or removed
        store::WriteBatch batch;
        const store::Term sub = Iri("http://www.w3.org/2000/01/rdf-schema#subClassOf");
        const store::Term a = Iri(Kr("Class" + std::to_string(rng_() % (kClasses + 2))));
        const store::Term b = Iri(Kr("Class" + std::to_string(rng_() % kClasses)));
        if (rng_() % 2 == 0) {
          batch.Add(a, sub, b, t_graph);
        } else {
          batch.Remove(a, sub, b, t_graph);
        }
        Commit(batch);
        break;
      }
    }
    ExpectSameAsRebuilt();
  }
  EXPECT_GE(steps_, kObjects * 2 + kSteps);
}

// Concurrent writers publish out of turn: the state a publication starts
// from may be several commits old. It steps over all of them at once (it
// rebuilt everything from scratch before, a stall of a whole derived state
// behind one tell) and equals a rebuild.
TEST_F(LiveDerivedTest, ALaggingStateStepsOverSeveralCommits) {
  Use(*current_);
  ExpectSameAsRebuilt();
  double newest = kT0 + kObjects;
  for (int round = 0; round < 12 && !HasFatalFailure(); ++round) {
    Use(*current_);
    skip_ = 1 + round % 5;
    const int commits = skip_ + 1;
    const int steps_before = steps_;
    for (int i = 0; i < commits; ++i) {
      const int object = static_cast<int>(rng_() % kObjects);
      if (i % 3 == 2) {
        // A perception in the past, so that past worlds are touched too.
        Perceive(object, kT0 + static_cast<double>(rng_() % kObjects) + 0.5);
      } else {
        Perceive(object, newest += 1);
      }
    }
    ASSERT_EQ(skip_, 0);
    ASSERT_EQ(steps_, steps_before + 1);
    ExpectSameAsRebuilt();
  }
}

TEST_F(LiveDerivedTest, LiveStateKeepsAnOverlayAndRebuildsPastItsLimit) {
  Use(*current_);
  auto world = current_->WorldAt(kInf, Semantics::kOriented);
  EXPECT_EQ(world->overlay_size(), 0u);
  double newest = kT0 + kObjects;
  Perceive(3, newest += 1);
  Use(*current_);
  world = current_->WorldAt(kInf, Semantics::kOriented);
  EXPECT_EQ(world->overlay_size(), 1u) << "one perception, one object in the overlay";
  size_t largest = 0;
  bool rebuilt = false;
  for (int i = 0; i < 3 * kObjects; ++i) {
    // Every object moves, and new ones arrive: more than the overlay holds.
    if (i % 3 == 0) objects_.push_back(Kr("Newcomer" + std::to_string(i)));
    Perceive(i % 3 == 0 ? static_cast<int>(objects_.size()) - 1 : i % kObjects, newest += 1);
    world = current_->WorldAt(kInf, Semantics::kOriented);
    largest = std::max(largest, world->overlay_size());
    rebuilt = rebuilt || world->overlay_size() == 0;
  }
  EXPECT_LE(largest, world->OverlayLimit());
  EXPECT_TRUE(rebuilt);
  ExpectSameAsRebuilt();
}

TEST_F(LiveDerivedTest, SchemaIsSharedUntilSchemaTriplesChange) {
  auto schema = current_->schema();
  Perceive(1, kT0 + kObjects + 5);
  EXPECT_EQ(current_->schema(), schema) << "a perception does not rebuild the schema";
  store::WriteBatch batch;
  batch.Add(Iri(Kr("Class20")), Iri("http://www.w3.org/2000/01/rdf-schema#subClassOf"),
            Iri(Kr("Class3")), Iri(store::kTerminologyGraph));
  Commit(batch);
  EXPECT_NE(current_->schema(), schema);
  auto c20 = store_->GetSnapshot().LookupIri(Kr("Class20"));
  auto c0 = store_->GetSnapshot().LookupIri(Kr("Class0"));
  ASSERT_TRUE(c20 && c0);
  const auto up = current_->Down(current_->super_classes, *c20);
  EXPECT_NE(std::find(up.begin(), up.end(), *c0), up.end()) << "Class20 < Class3 < Class1 < Class0";
}

TEST_F(LiveDerivedTest, AllPairsAsAtomsAreSharedPerStateAndNameTheStatesPairs) {
  SpatialAtoms atoms;
  double newest = kT0 + kObjects;
  std::shared_ptr<const WorldState> before;
  std::shared_ptr<const SpatialAtoms::AtomPairs> before_pairs;
  size_t nonempty = 0;
  for (int step = 0; step < 8; ++step) {
    Perceive(static_cast<int>(rng_() % kObjects), newest += 1);
    const store::Snapshot& snap = current_->snapshot();
    auto world = current_->WorldAt(kInf, Semantics::kOriented);
    for (Relation rel : {Relation::kInContGeneric, Relation::kOnPhysical}) {
      auto pairs = atoms.AllPairs(world, rel, snap);
      ASSERT_NE(pairs, nullptr);
      EXPECT_EQ(atoms.AllPairs(world, rel, snap).get(), pairs.get())
          << "step " << step << ": a second ask of the same state shares its vector";
      std::vector<std::pair<uint64_t, uint64_t>> ids;
      world->AllPairs(rel, &ids);
      ASSERT_EQ(pairs->size(), ids.size()) << "step " << step;
      for (size_t i = 0; i < ids.size(); ++i) {
        EXPECT_EQ(engine::AtomName((*pairs)[i][0]),
                  snap.Get(static_cast<TermId>(ids[i].first)).value);
        EXPECT_EQ(engine::AtomName((*pairs)[i][1]),
                  snap.Get(static_cast<TermId>(ids[i].second)).value);
      }
      nonempty += ids.empty() ? 0 : 1;
      if (rel == Relation::kInContGeneric) {
        // A perception makes a new live state: its pairs are not the old state's vector.
        if (before) {
          EXPECT_NE(pairs.get(), before_pairs.get()) << "step " << step;
        }
        before = world;
        before_pairs = pairs;
      }
    }
  }
  EXPECT_GT(nonempty, 8u) << "the kitchen's boxes stand in both relations";
  EXPECT_LE(atoms.cached_pairs(), 8u);
  // A literal is no object: no atoms are made for it.
  std::vector<engine::AtomId> out;
  auto lit = current_->snapshot().Lookup(store::Term::Double(0.01));
  ASSERT_TRUE(lit.has_value());
  EXPECT_FALSE(atoms.Atoms(current_->snapshot(), {*lit}, &out));
}

}  // namespace
}  // namespace somkb::reason::internal
