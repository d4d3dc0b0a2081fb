// SPDX-License-Identifier: BSD-3-Clause
#include "somkb/cogmap/concepts.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace somkb::cogmap {
namespace {

PlaceConcepts OfficesAndACorridor() {
  PlaceConcepts c;
  c.AddPlace("office", {"shelf", "copier"});
  c.AddPlace("office", {"shelf", "table"});
  c.AddPlace("office", {"table"});
  c.AddPlace("corridor", {"book"});
  return c;
}

TEST(PlaceConceptsTest, LaplaceRuleOfSuccessionByHand) {
  const PlaceConcepts c = OfficesAndACorridor();
  EXPECT_DOUBLE_EQ(c.Likelihood("shelf", "office"), 3.0 / 5.0);   // (2 + 1) / (3 + 2)
  EXPECT_DOUBLE_EQ(c.Likelihood("copier", "office"), 2.0 / 5.0);  // (1 + 1) / (3 + 2)
  EXPECT_DOUBLE_EQ(c.Likelihood("book", "office"), 1.0 / 5.0);    // never seen in an office
  EXPECT_DOUBLE_EQ(c.Likelihood("book", "corridor"), 2.0 / 3.0);  // (1 + 1) / (1 + 2)
  EXPECT_DOUBLE_EQ(c.Likelihood("mug", "kitchen"), 1.0 / 2.0);    // no kitchen mapped yet
}

TEST(PlaceConceptsTest, SerializeRoundTripsAndBadLinesNameTheLine) {
  const PlaceConcepts c = OfficesAndACorridor();
  Result<PlaceConcepts> back = PlaceConcepts::Parse(c.Serialize(), "c.txt");
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_DOUBLE_EQ(back->Likelihood("shelf", "office"), 0.6);
  Result<PlaceConcepts> bad =
      PlaceConcepts::Parse("PLACES office 3\nOBJECT office mug x\n", "c.txt");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("c.txt:2"), std::string::npos) << bad.status();
  Result<PlaceConcepts> over = PlaceConcepts::Parse("PLACES office 1\nOBJECT office mug 2\n", "c");
  EXPECT_FALSE(over.ok());
}

TEST(PlaceClassifierTest, BayesUpdateByHand) {
  const PlaceConcepts c = OfficesAndACorridor();
  ClassifierOptions uniform;
  uniform.prior_from_counts = false;
  PlaceClassifier cls(&c, uniform);
  EXPECT_DOUBLE_EQ(cls.beliefs().at("office"), 0.5);
  cls.Observe("shelf", 1.0);
  // 0.6 * 0.5 / (0.6 * 0.5 + 1/3 * 0.5)
  EXPECT_NEAR(cls.beliefs().at("office"), 0.6 / (0.6 + 1.0 / 3.0), 1e-12);
  const double after_shelf = cls.beliefs().at("office");
  cls.Observe("shelf", 1.0);  // the same type again adds nothing
  EXPECT_DOUBLE_EQ(cls.beliefs().at("office"), after_shelf);
  // A half-believed book: the mix of the Bayes update and the prior.
  cls.Observe("book", 0.5);
  const double po = after_shelf * 0.2, pc = (1 - after_shelf) * 2.0 / 3.0;
  EXPECT_NEAR(cls.beliefs().at("office"), 0.5 * po / (po + pc) + 0.5 * after_shelf, 1e-12);
}

TEST(PlaceClassifierTest, PriorFromPlaceCountsByHand) {
  // Three offices and a corridor: P(office) = (3 + 1) / (4 + 2), P(corridor) = 2 / 6.
  const PlaceConcepts c = OfficesAndACorridor();
  PlaceClassifier cls(&c);
  EXPECT_NEAR(cls.beliefs().at("office"), 4.0 / 6.0, 1e-12);
  EXPECT_NEAR(cls.beliefs().at("corridor"), 2.0 / 6.0, 1e-12);
  // A book: office 1/5 x 4/6 against corridor 2/3 x 2/6.
  cls.Observe("book", 1.0);
  const double po = 0.2 * 4 / 6, pc = 2.0 / 3 * 2 / 6;
  EXPECT_NEAR(cls.beliefs().at("office"), po / (po + pc), 1e-12);
  cls.Reset();
  EXPECT_NEAR(cls.beliefs().at("office"), 4.0 / 6.0, 1e-12);
}

TEST(PlaceClassifierTest, DecidesOnlyWhenDistinctAndAboveThreshold) {
  PlaceConcepts c;
  for (int i = 0; i < 8; ++i) c.AddPlace("office", {"shelf", "copier", "table"});
  for (int i = 0; i < 8; ++i) c.AddPlace("corridor", {"book", "tea", "table"});
  PlaceClassifier cls(&c);
  cls.Observe("table", 1.0);  // in every place of both: no evidence
  EXPECT_FALSE(cls.Decide().decided);
  EXPECT_NEAR(cls.Decide().margin, 0, 1e-12);
  cls.Observe("shelf", 1.0);  // 0.9 vs 0.1
  const PlaceClassifier::Decision d = cls.Decide();
  EXPECT_TRUE(d.decided);
  EXPECT_EQ(d.category, "office");
  EXPECT_NEAR(d.belief, 0.9, 1e-12);
}

// Six objects of an office at fixed places; `moved` of them displaced, the
// whole seen in another frame with a little noise.
Place MakePlace(int id, const std::vector<std::pair<std::string, Eigen::Vector3d>>& objects) {
  Place p;
  p.id = id;
  p.category = "office";
  for (size_t i = 0; i < objects.size(); ++i) {
    ObjectNode o;
    o.id = static_cast<int>(100 * id + i);
    o.type = objects[i].first;
    o.position = objects[i].second;
    o.covariance = 0.03 * 0.03 * Eigen::Matrix3d::Identity();
    o.existence = 0.9;
    p.objects.push_back(o);
  }
  p.RebuildRelations();
  return p;
}

std::vector<std::pair<std::string, Eigen::Vector3d>> SvOffice() {
  return {{"shelf", {0.5, 3.5, 1.0}},    {"copier", {3.2, 3.6, 0.5}},
          {"carton", {1.8, 0.6, 0.3}},   {"table", {2.0, 2.0, 0.75}},
          {"logitech", {2.3, 2.1, 0.8}}, {"cartridge", {3.5, 0.8, 0.1}}};
}

// The same types laid out differently: a similar office.
std::vector<std::pair<std::string, Eigen::Vector3d>> SimilarOffice() {
  return {{"shelf", {3.4, 0.4, 1.0}},    {"copier", {0.6, 0.5, 0.5}},
          {"carton", {2.9, 3.1, 0.3}},   {"table", {1.0, 2.5, 0.75}},
          {"logitech", {1.1, 2.7, 0.8}}, {"cartridge", {0.3, 3.6, 0.1}}};
}

// `same_frame`: entered through the same door (the place frame sits at its
// end), so only noise separates the frames; otherwise the revisit is seen
// from a reference 30 degrees turned and 2 m away (another door, say).
Place Revisit(int id,
              std::vector<std::pair<std::string, Eigen::Vector3d>> objects,
              const std::vector<int>& moved,
              unsigned seed,
              bool same_frame = false) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0, 0.02);
  for (int m : moved) objects[m].second += Eigen::Vector3d(1.6, -1.3, 0);
  const double a = same_frame ? 0.0 : 0.5;
  const Eigen::Vector3d offset =
      same_frame ? Eigen::Vector3d::Zero() : Eigen::Vector3d(2.0, -1.0, 0);
  Eigen::Matrix3d R;
  R << std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1;
  for (auto& [type, p] : objects) {
    p = R * p + offset;
    p += Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
  }
  return MakePlace(id, objects);
}

TEST(PlaceRecognitionTest, RecognisedAfterTwoObjectsMovedAndNotConfused) {
  const std::vector<Place> known = {MakePlace(1, SvOffice()), MakePlace(2, SimilarOffice())};
  // Carton and logitech moved; entered through the same door as before.
  const Place observed = Revisit(9, SvOffice(), {2, 4}, 7, true);
  const Recognition r = RecognisePlace(observed, known, "office", MatchOptions{});
  ASSERT_TRUE(r.recognised) << "score " << r.best.score << " margin " << r.margin;
  EXPECT_EQ(r.best.place, 1);
  EXPECT_EQ(r.best.matches, 4);
  EXPECT_NEAR(r.best.score, 4.0 / 6.0, 1e-12);
  EXPECT_TRUE(r.best.anchored);
  EXPECT_NEAR(r.best.evidence, 4.0 / 6.0 + MatchOptions{}.anchor_bonus, 1e-12);
  for (const auto& [i, j] : r.best.pairs) EXPECT_EQ(i, j);  // the unmoved four
  // The similar office matches only up to a rotation, if at all.
  ASSERT_EQ(r.candidates.size(), 2u);
  EXPECT_FALSE(r.candidates[1].anchored);
  // The similar office, revisited with its own two objects moved, is itself.
  const Place other = Revisit(10, SimilarOffice(), {0, 5}, 8, true);
  const Recognition r2 = RecognisePlace(other, known, "office", MatchOptions{});
  ASSERT_TRUE(r2.recognised);
  EXPECT_EQ(r2.best.place, 2);
  // Only places of the chosen category are considered.
  EXPECT_FALSE(RecognisePlace(observed, known, "corridor", MatchOptions{}).recognised);
}

TEST(PlaceRecognitionTest, InAnotherFrameOneMovedObjectIsRecognisedTwoAreNotEnough) {
  const std::vector<Place> known = {MakePlace(1, SvOffice()), MakePlace(2, SimilarOffice())};
  // Seen from a turned frame, the four unmoved objects agree only up to the
  // rotation: 4 / 6 is below the threshold without the frame's agreement.
  const Recognition two =
      RecognisePlace(Revisit(9, SvOffice(), {2, 4}, 7), known, "office", MatchOptions{});
  EXPECT_EQ(two.best.place, 1);
  EXPECT_EQ(two.best.matches, 4);
  EXPECT_FALSE(two.best.anchored);
  EXPECT_NEAR(two.best.frame_rotation, -0.5, 0.05);  // observed -> known undoes the turn
  EXPECT_FALSE(two.recognised);
  // One moved: 5 / 6 is enough on its own.
  const Recognition one =
      RecognisePlace(Revisit(9, SvOffice(), {4}, 7), known, "office", MatchOptions{});
  ASSERT_TRUE(one.recognised) << "evidence " << one.best.evidence << " margin " << one.margin;
  EXPECT_EQ(one.best.place, 1);
  EXPECT_NEAR(one.best.evidence, 5.0 / 6.0, 1e-12);
}

TEST(PlaceRecognitionTest, NovelPlaceWithTheSameTypesIsNotRecognised) {
  const std::vector<Place> known = {MakePlace(1, SvOffice()), MakePlace(2, SimilarOffice())};
  const Place novel = MakePlace(3, {{"shelf", {1.5, 0.4, 1.0}},
                                    {"copier", {0.4, 2.2, 0.5}},
                                    {"carton", {3.6, 1.9, 0.3}},
                                    {"table", {2.6, 3.3, 0.75}},
                                    {"logitech", {0.2, 0.3, 0.8}},
                                    {"cartridge", {1.9, 1.2, 0.1}}});
  const Recognition r = RecognisePlace(novel, known, "office", MatchOptions{});
  std::string pairs;
  for (const auto& [i, j] : r.best.pairs)
    pairs += " " + std::to_string(i) + "-" + std::to_string(j);
  EXPECT_FALSE(r.recognised) << "matched place " << r.best.place << " with" << pairs;
  // Three of its objects happen to form a triangle within 0.3 m of the
  // similar office's: half the nodes, below the threshold.
  EXPECT_LE(r.best.score, 0.5);
}

TEST(MapUpdateTest, ReinforcesFusesAddsAndForgetsOverVisits) {
  Place known = MakePlace(1, SvOffice());
  int next_id = 1000;
  UpdateOptions opts;  // decay 0.5, prune below 0.2
  // Three visits in which the carton (index 2) and the logitech (4) sit elsewhere.
  for (int visit = 1; visit <= 3; ++visit) {
    const Place observed = Revisit(9, SvOffice(), {2, 4}, 20 + visit);
    const PlaceMatch m = MatchPlaces(observed, known, MatchOptions{});
    ASSERT_GE(m.matches, 4) << "visit " << visit;
    const UpdateStats s = UpdatePlace(known, observed, m, opts, &next_id);
    if (visit == 1) {
      EXPECT_EQ(s.reinforced, 4);
      EXPECT_EQ(s.decayed, 2);
      EXPECT_EQ(s.added, 2);  // the carton and logitech at their new places
      EXPECT_EQ(s.pruned, 0);
      EXPECT_EQ(known.objects.size(), 8u);
    }
    if (visit == 2) {
      // 0.9 -> 0.45 -> 0.225: the old carton and logitech still there.
      EXPECT_EQ(s.pruned, 0);
    }
    if (visit == 3) {
      EXPECT_EQ(s.pruned, 2);  // 0.1125 < 0.2
      EXPECT_EQ(s.added, 0);
    }
  }
  EXPECT_EQ(known.objects.size(), 6u);
  EXPECT_EQ(known.visits, 3);
  for (const ObjectNode& o : known.objects) EXPECT_GT(o.existence, 0.9) << o.type;
  // The shelf stayed in the known frame and its covariance shrank with fusion.
  EXPECT_NEAR((known.objects[0].position - Eigen::Vector3d(0.5, 3.5, 1.0)).norm(), 0, 0.05);
  EXPECT_LT(known.objects[0].covariance(0, 0), 0.03 * 0.03);
  EXPECT_EQ(known.relations.size(), 15u);
}

TEST(MapUpdateTest, RemoveUnseenDropsAtOnce) {
  Place known = MakePlace(1, SvOffice());
  int next_id = 1000;
  UpdateOptions opts;
  opts.remove_unseen = true;
  const Place observed = Revisit(9, SvOffice(), {2, 4}, 5);
  const UpdateStats s =
      UpdatePlace(known, observed, MatchPlaces(observed, known, MatchOptions{}), opts, &next_id);
  EXPECT_EQ(s.pruned, 2);
  EXPECT_EQ(known.objects.size(), 6u);
}

}  // namespace
}  // namespace somkb::cogmap
