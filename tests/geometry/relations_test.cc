// SPDX-License-Identifier: BSD-3-Clause
#include "somkb/geometry/relations.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "somkb/geometry/spatial_index.h"
#include "somkb/geometry/world_state.h"

namespace somkb::geometry {
namespace {

OrientedBox At(double x, double y, double z, double d, double w, double h, double yaw = 0) {
  return OrientedBox::FromTranslationQuaternion(
      Eigen::Vector3d(x, y, z),
      Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ())),
      Eigen::Vector3d(d, w, h));
}

// KnowRob's test_comp_spatial.owl scene, as numbers.
struct Fixture {
  OrientedBox cupboard = At(1, 1, 0.5, 1, 1, 1);
  OrientedBox cup1 = At(1.25, 0.75, 1.05, 0.1, 0.1, 0.1);
  OrientedBox cup2 = At(1, 1, 1.05, 0.1, 0.1, 0.1);
  OrientedBox cup3 = At(1, 1, 0.5, 0.1, 0.1, 0.1);
};

class SpatialSemanticsTest : public ::testing::TestWithParam<Semantics> {};

TEST_P(SpatialSemanticsTest, KnowRobFixtureRelations) {
  const Fixture f;
  const Semantics s = GetParam();
  EXPECT_TRUE(Holds(Relation::kInCenterOf, f.cup3, f.cupboard, s));
  EXPECT_TRUE(Holds(Relation::kInContGeneric, f.cup3, f.cupboard, s));
  EXPECT_FALSE(Holds(Relation::kInContGeneric, f.cup1, f.cupboard, s));
  EXPECT_FALSE(Holds(Relation::kInContGeneric, f.cup2, f.cupboard, s));
  EXPECT_FALSE(Holds(Relation::kInContGeneric, f.cupboard, f.cup3, s));
  EXPECT_TRUE(Holds(Relation::kInFrontOf, f.cup1, f.cup2, s));
  EXPECT_FALSE(Holds(Relation::kInFrontOf, f.cup2, f.cup1, s));
  EXPECT_TRUE(Holds(Relation::kOnPhysical, f.cup1, f.cupboard, s));
  EXPECT_FALSE(Holds(Relation::kOnPhysical, f.cup3, f.cupboard, s));
  EXPECT_FALSE(Holds(Relation::kOnPhysical, f.cupboard, f.cup1, s));
  EXPECT_TRUE(Holds(Relation::kAboveOf, f.cup1, f.cupboard, s));
  EXPECT_FALSE(Holds(Relation::kAboveOf, f.cup3, f.cupboard, s));
  EXPECT_TRUE(Holds(Relation::kBelowOf, f.cupboard, f.cup1, s));
  EXPECT_FALSE(Holds(Relation::kBelowOf, f.cup1, f.cupboard, s));
  EXPECT_TRUE(Holds(Relation::kToTheLeftOf, f.cup2, f.cup1, s));
  EXPECT_FALSE(Holds(Relation::kToTheLeftOf, f.cup1, f.cup2, s));
  EXPECT_TRUE(Holds(Relation::kToTheRightOf, f.cup1, f.cup2, s));
  EXPECT_TRUE(Holds(Relation::kToTheSideOf, f.cup1, f.cup2, s));
  EXPECT_TRUE(Holds(Relation::kToTheSideOf, f.cup2, f.cup1, s));
  EXPECT_FALSE(Holds(Relation::kToTheSideOf, f.cup2, f.cupboard, s));  // 0.55 m apart in z
}

INSTANTIATE_TEST_SUITE_P(BothSemantics,
                         SpatialSemanticsTest,
                         ::testing::Values(Semantics::kOriented, Semantics::kKnowRobAabb));

TEST(SpatialTest, ContainmentMarginIsFiveCentimetres) {
  const OrientedBox box = At(0, 0, 0, 1, 1, 1);
  // Inner 0.2 box: its +x face at 0.54 (inside the 0.55 limit), then at 0.56.
  EXPECT_TRUE(
      Holds(Relation::kInContGeneric, At(0.44, 0, 0, 0.2, 0.2, 0.2), box, Semantics::kOriented));
  EXPECT_FALSE(
      Holds(Relation::kInContGeneric, At(0.46, 0, 0, 0.2, 0.2, 0.2), box, Semantics::kOriented));
}

TEST(SpatialTest, RotatedCupboardGivesExactInsideOutside) {
  // A 2 x 0.4 x 1 cupboard turned by 45 degrees. A cup at (0.6, 0.6) lies on
  // its long diagonal axis: inside the rotated box, although KnowRob's
  // axis-aligned reading (x in [-1,1], y in [-0.2,0.2]) says outside.
  const double yaw = M_PI / 4;
  const OrientedBox cupboard = At(0, 0, 0.5, 2, 0.4, 1, yaw);
  const OrientedBox inside = At(0.6, 0.6, 0.5, 0.1, 0.1, 0.1, yaw);
  EXPECT_TRUE(Holds(Relation::kInContGeneric, inside, cupboard, Semantics::kOriented));
  EXPECT_FALSE(Holds(Relation::kInContGeneric, inside, cupboard, Semantics::kKnowRobAabb));
  // A cup at (0.9, 0) is inside the axis-aligned reading but outside the real box.
  const OrientedBox outside = At(0.9, 0, 0.5, 0.1, 0.1, 0.1);
  EXPECT_FALSE(Holds(Relation::kInContGeneric, outside, cupboard, Semantics::kOriented));
  EXPECT_TRUE(Holds(Relation::kInContGeneric, outside, cupboard, Semantics::kKnowRobAabb));
  // The rotated footprint decides on_Physical too.
  EXPECT_TRUE(Holds(Relation::kOnPhysical, At(0.6, 0.6, 1.05, 0.1, 0.1, 0.1), cupboard,
                    Semantics::kOriented));
  EXPECT_FALSE(Holds(Relation::kOnPhysical, At(0.9, 0, 1.05, 0.1, 0.1, 0.1), cupboard,
                     Semantics::kOriented));
}

TEST(SpatialTest, RowMajorPoseMatchesQuaternion) {
  const double yaw = 0.3;
  const OrientedBox q = At(1, 2, 3, 1, 1, 1, yaw);
  std::array<double, 16> m{};
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) m[static_cast<size_t>(4 * r + c)] = q.pose.matrix()(r, c);
  }
  const OrientedBox r = OrientedBox::FromRowMajor(m, Eigen::Vector3d(1, 1, 1));
  EXPECT_NEAR((r.pose.matrix() - q.pose.matrix()).norm(), 0, 1e-12);
  EXPECT_DOUBLE_EQ(m[3], 1.0);   // m03 = x
  EXPECT_DOUBLE_EQ(m[7], 2.0);   // m13 = y
  EXPECT_DOUBLE_EQ(m[11], 3.0);  // m23 = z
}

TEST(SpatialTest, RelationNamesRoundTrip) {
  for (Relation r : {Relation::kInContGeneric, Relation::kOnPhysical, Relation::kAboveOf,
                     Relation::kBelowOf, Relation::kToTheLeftOf, Relation::kToTheRightOf,
                     Relation::kToTheSideOf, Relation::kInFrontOf, Relation::kInCenterOf}) {
    EXPECT_EQ(RelationFromName(RelationName(r)), r);
    EXPECT_EQ(RelationFromPropertyName(RelationPropertyName(r)), r);
  }
  EXPECT_EQ(RelationFromPropertyName("in-ContGeneric"), Relation::kInContGeneric);
  EXPECT_FALSE(RelationFromName("nonsense").has_value());
}

TEST(SpatialIndexTest, AgreesWithBruteForce) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> pos(0, 10);
  std::uniform_real_distribution<double> ext(0.01, 1.5);
  std::vector<Eigen::AlignedBox3d> items;
  for (int i = 0; i < 2000; ++i) {
    Eigen::Vector3d lo(pos(rng), pos(rng), pos(rng));
    items.emplace_back(lo, lo + Eigen::Vector3d(ext(rng), ext(rng), ext(rng)));
  }
  SpatialIndex index;
  index.Build(items);
  for (int q = 0; q < 200; ++q) {
    Eigen::Vector3d lo(pos(rng), pos(rng), pos(rng));
    Eigen::AlignedBox3d region(lo, lo + Eigen::Vector3d(ext(rng), ext(rng), ext(rng)));
    std::vector<uint32_t> got;
    index.Query(region, &got);
    std::sort(got.begin(), got.end());
    std::vector<uint32_t> want;
    for (uint32_t i = 0; i < items.size(); ++i) {
      if (items[i].intersects(region)) want.push_back(i);
    }
    ASSERT_EQ(got, want) << "query " << q;
    // Containing a (possibly inverted, i.e. shrunk past its centre) box, and within a region.
    const Eigen::Vector3d shrink = Eigen::Vector3d::Constant(q % 2 == 0 ? 0.05 : 0.4);
    const Eigen::Vector3d clo = region.min() + shrink, chi = region.max() - shrink;
    got.clear();
    index.QueryContaining(clo, chi, &got);
    std::sort(got.begin(), got.end());
    want.clear();
    for (uint32_t i = 0; i < items.size(); ++i) {
      if ((items[i].min().array() <= clo.array()).all() &&
          (items[i].max().array() >= chi.array()).all()) {
        want.push_back(i);
      }
    }
    ASSERT_EQ(got, want) << "containing " << q;
    const Eigen::AlignedBox3d big(region.min(), region.max() + Eigen::Vector3d::Constant(2.0));
    got.clear();
    index.QueryWithin(big, &got);
    std::sort(got.begin(), got.end());
    want.clear();
    for (uint32_t i = 0; i < items.size(); ++i) {
      if (big.contains(items[i])) want.push_back(i);
    }
    ASSERT_EQ(got, want) << "within " << q;
  }
}

// Every relation, every mode: the indexed answers equal the brute-force ones
// on random scenes with rotated boxes, for a state built at once and for one
// updated from it (moved, removed and added objects in its overlay).
TEST(WorldStateTest, IndexedRelationsAgreeWithBruteForce) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> pos(0, 3);
  std::uniform_real_distribution<double> ext(0.05, 1.2);
  std::uniform_real_distribution<double> yaw(0, M_PI);
  auto box = [&](uint64_t i) {
    return At(pos(rng), pos(rng), pos(rng), ext(rng), ext(rng), ext(rng),
              i % 3 == 0 ? yaw(rng) : 0);
  };
  for (Semantics s : {Semantics::kOriented, Semantics::kKnowRobAabb}) {
    std::vector<WorldState::Entry> entries;
    for (uint64_t i = 1; i <= 300; ++i) entries.push_back({i * 3, box(i)});
    auto built = WorldState::Build(entries, s);
    std::vector<WorldState::Change> changes;
    for (uint64_t i = 1; i <= 300; i += 10) changes.push_back({i * 3, box(i)});        // moved
    for (uint64_t i = 5; i <= 300; i += 30) changes.push_back({i * 3, std::nullopt});  // removed
    for (uint64_t i = 1; i <= 10; ++i) changes.push_back({1000 + i, box(i)});          // added
    auto updated = built->Update(changes);
    ASSERT_GT(updated->overlay_size(), 0u);
    ASSERT_EQ(updated->size(), 300u - 10u + 10u);
    // And once more on top: an overlay object moved again, a base one
    // removed, so that the base's cached pairs are filtered twice over.
    auto twice = updated->Update({{1003, box(3)}, {6, std::nullopt}, {9, box(4)}});
    ASSERT_EQ(twice->size(), updated->size() - 1);
    for (const auto& state : {built, updated, twice}) {
      const std::vector<WorldState::Entry> all = state->Entries();
      ASSERT_EQ(all.size(), state->size());
      for (int ri = 0; ri <= static_cast<int>(Relation::kInCenterOf); ++ri) {
        const Relation rel = static_cast<Relation>(ri);
        std::vector<std::pair<uint64_t, uint64_t>> want;
        for (const auto& a : all) {
          for (const auto& b : all) {
            if (a.object != b.object && Holds(rel, a.box, b.box, s))
              want.emplace_back(a.object, b.object);
          }
        }
        std::vector<std::pair<uint64_t, uint64_t>> got;
        state->AllPairs(rel, &got);
        ASSERT_EQ(got, want) << RelationName(rel);
        ASSERT_FALSE(want.empty()) << RelationName(rel) << ": the scene tests nothing";
        ASSERT_FALSE(rel != Relation::kInFrontOf && want.size() > 20000) << RelationName(rel);
        for (const auto& e : all) {
          std::vector<uint64_t> firsts, seconds;
          state->Related(rel, e.object, /*known_is_first=*/true, &seconds);
          state->Related(rel, e.object, /*known_is_first=*/false, &firsts);
          std::vector<uint64_t> want_seconds, want_firsts;
          for (const auto& [a, b] : want) {
            if (a == e.object) want_seconds.push_back(b);
            if (b == e.object) want_firsts.push_back(a);
          }
          std::sort(want_firsts.begin(), want_firsts.end());
          ASSERT_EQ(seconds, want_seconds) << RelationName(rel) << " (+,-) " << e.object;
          ASSERT_EQ(firsts, want_firsts) << RelationName(rel) << " (-,+) " << e.object;
        }
      }
    }
  }
}

}  // namespace
}  // namespace somkb::geometry
