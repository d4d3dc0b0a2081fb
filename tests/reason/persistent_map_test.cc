// SPDX-License-Identifier: BSD-3-Clause
#include "somkb/reason/persistent_map.h"

#include <gtest/gtest.h>

#include <limits>
#include <map>
#include <random>

namespace somkb::reason {
namespace {

TEST(PersistentMapTest, AgreesWithStdMapAndKeepsOldVersions) {
  std::mt19937_64 rng(3);
  PersistentMap<int> map;
  std::map<uint64_t, int> model;
  std::vector<std::pair<PersistentMap<int>, std::map<uint64_t, int>>> versions;
  for (int i = 0; i < 3000; ++i) {
    // Small keys, clustered keys and keys using all 64 bits.
    const uint64_t key = i % 3 == 0 ? rng() % 100 : i % 3 == 1 ? 5000 + rng() % 64 : rng();
    if (rng() % 4 == 0 && !model.empty()) {
      auto it = model.lower_bound(key);
      if (it == model.end()) it = model.begin();
      EXPECT_TRUE(map.Erase(it->first));
      model.erase(it);
    } else {
      map.Set(key, i);
      model[key] = i;
    }
    if (i % 300 == 0) versions.emplace_back(map, model);
  }
  versions.emplace_back(map, model);
  for (const auto& [m, ref] : versions) {
    ASSERT_EQ(m.size(), ref.size());
    std::vector<std::pair<uint64_t, int>> seen;
    m.ForEach([&](uint64_t k, int v) { seen.emplace_back(k, v); });
    const std::vector<std::pair<uint64_t, int>> expected(ref.begin(), ref.end());
    EXPECT_EQ(seen, expected);
    for (int probe = 0; probe < 200; ++probe) {
      const uint64_t k = probe % 2 == 0 ? rng() : rng() % 6000;
      auto it = ref.upper_bound(k);
      auto floor = m.Floor(k);
      if (it == ref.begin()) {
        EXPECT_FALSE(floor.has_value()) << k;
      } else {
        --it;
        ASSERT_TRUE(floor.has_value()) << k;
        EXPECT_EQ(floor->first, it->first);
        EXPECT_EQ(*floor->second, it->second);
      }
      const int* found = m.Find(k);
      EXPECT_EQ(found != nullptr, ref.count(k) != 0);
    }
  }
}

TEST(PersistentMapTest, OrderedKeysKeepTheOrderOfDoubles) {
  const double xs[] = {
      -std::numeric_limits<double>::infinity(), -1e300, -2.5, -0.0, 0.0, 1e-300, 3, 1.7e9,
      std::numeric_limits<double>::infinity()};
  for (size_t i = 0; i + 1 < std::size(xs); ++i) {
    EXPECT_LE(OrderedKey(xs[i]), OrderedKey(xs[i + 1])) << xs[i];
    EXPECT_EQ(FromOrderedKey(OrderedKey(xs[i])), xs[i]);
  }
}

}  // namespace
}  // namespace somkb::reason
