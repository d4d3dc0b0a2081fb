// SPDX-License-Identifier: BSD-3-Clause
#include "somkb/reason/timeline.h"

#include <gtest/gtest.h>

#include <cmath>

namespace somkb::reason {
namespace {

TEST(TimelineTest, DetectionValidFromItsStartUntilTheNext) {
  PerceptionTimeline t;
  auto det = [](double start, uint64_t id) {
    Detection d;
    d.start = start;
    d.perception = id;
    return d;
  };
  t.Add(5, det(30, 103));
  t.Add(5, det(10, 101));
  t.Add(5, det(20, 102));
  t.Add(6, det(15, 201));
  t.Finish();
  EXPECT_EQ(t.At(5, 9.999), nullptr);
  EXPECT_EQ(t.At(5, 10)->perception, 101u);
  EXPECT_EQ(t.At(5, 19.9)->perception, 101u);
  EXPECT_EQ(t.At(5, 20)->perception, 102u);
  EXPECT_EQ(t.At(5, 25)->perception, 102u);
  EXPECT_EQ(t.At(5, 30)->perception, 103u);
  EXPECT_EQ(t.At(5, 1e12)->perception, 103u);
  EXPECT_EQ(t.Latest(5)->perception, 103u);
  EXPECT_EQ(t.At(7, 100), nullptr);
  EXPECT_EQ(t.At(6, 14), nullptr);
  EXPECT_EQ(t.CanonicalTime(17), 15);
  EXPECT_EQ(t.CanonicalTime(20), 20);
  EXPECT_TRUE(std::isinf(t.CanonicalTime(1)));
  EXPECT_EQ(t.perception_count(), 4u);
}

}  // namespace
}  // namespace somkb::reason
