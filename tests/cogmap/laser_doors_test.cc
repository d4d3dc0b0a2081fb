// SPDX-License-Identifier: BSD-3-Clause
#include "somkb/cogmap/laser_doors.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>

namespace somkb::cogmap {
namespace {

constexpr double kPi = std::numbers::pi;

struct Wall {
  Eigen::Vector2d a, b;
};

// A `beams`-beam, 180-degree scan of `walls` from `pose` with range noise sigma.
LaserScan Cast(const std::vector<Wall>& walls,
               const Pose2& pose,
               double sigma,
               unsigned seed,
               int beams = 181) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0, sigma);
  LaserScan scan;
  scan.pose = pose;
  scan.angle_min = -kPi / 2;
  scan.angle_increment = kPi / (beams - 1);
  scan.max_range = 20;
  for (int i = 0; i < beams; ++i) {
    const double a = pose.theta + scan.Bearing(i);
    const Eigen::Vector2d o(pose.x, pose.y), d(std::cos(a), std::sin(a));
    double best = std::numeric_limits<double>::infinity();
    for (const Wall& w : walls) {
      const Eigen::Vector2d e = w.b - w.a;
      const double den = d.x() * e.y() - d.y() * e.x();
      if (std::abs(den) < 1e-12) continue;
      const Eigen::Vector2d ao = w.a - o;
      const double t = (ao.x() * e.y() - ao.y() * e.x()) / den;
      const double u = (ao.x() * d.y() - ao.y() * d.x()) / den;
      if (t > 0 && u >= 0 && u <= 1) best = std::min(best, t);
    }
    scan.ranges.push_back(static_cast<float>(std::isfinite(best) ? best + noise(rng) : 81.9));
  }
  return scan;
}

// A wall along y = 2 with a 0.9 m door from x = 0.5 to x = 1.4, a room behind.
std::vector<Wall> WallWithDoor() {
  return {{{-4, 2}, {0.5, 2}}, {{1.4, 2}, {5, 2}}, {{-4, 5}, {5, 5}}, {{-4, 2}, {-4, 5}}};
}

TEST(ExtractLinesTest, StraightWallIsOneSegment) {
  const LaserScan scan = Cast({{{-6, 2}, {6, 2}}}, Pose2{0, 0, kPi / 2}, 0.0, 1);
  const std::vector<LineSegment> lines = ExtractLines(scan, SplitMergeOptions{});
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_NEAR(lines[0].p0.x(), 2, 0.01);  // sensor frame: the wall is 2 m ahead (x)
  EXPECT_NEAR(lines[0].p1.x(), 2, 0.01);
}

TEST(ExtractLinesTest, CornerSplitsIntoTwo) {
  const LaserScan scan = Cast({{{-3, 2}, {2, 2}}, {{2, 2}, {2, -3}}}, Pose2{0, 0, 0}, 0.0, 1);
  const std::vector<LineSegment> lines = ExtractLines(scan, SplitMergeOptions{});
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_NEAR(
      std::abs(
          (lines[0].p1 - lines[0].p0).normalized().dot((lines[1].p1 - lines[1].p0).normalized())),
      0, 0.02);
}

TEST(DetectDoorsTest, DoorInASyntheticScanAtTheRightWidthAndPose) {
  const LaserScan scan = Cast(WallWithDoor(), Pose2{0.8, 0, kPi / 2}, 0.005, 2);
  const std::vector<DoorCandidate> doors = DetectDoors(scan, DoorDetectorOptions{});
  ASSERT_EQ(doors.size(), 1u);
  // The beams are 1 degree apart: at 2 m a flank end is within ~4 cm of the jamb.
  EXPECT_NEAR(doors[0].width, 0.9, 0.08);
  const Eigen::Vector2d c = 0.5 * (doors[0].a + doors[0].b);
  EXPECT_NEAR(c.x(), 0.95, 0.05);
  EXPECT_NEAR(c.y(), 2.0, 0.03);
}

// The beam directions are cached per scan geometry: scans of another beam
// count (a log switching lasers, or two logs in one process) must not reuse them.
TEST(DetectDoorsTest, SameDoorWhateverTheBeamCountOfTheScanBefore) {
  for (int beams : {181, 361, 181, 91}) {
    const LaserScan scan = Cast(WallWithDoor(), Pose2{0.8, 0, kPi / 2}, 0.0, 2, beams);
    const std::vector<DoorCandidate> doors = DetectDoors(scan, DoorDetectorOptions{});
    ASSERT_EQ(doors.size(), 1u) << beams << " beams";
    // The flank ends are within one beam spacing (at 2-2.3 m) of the jambs.
    const double slack = 2.3 * kPi / (beams - 1) + 0.01;
    EXPECT_NEAR(std::min(doors[0].a.x(), doors[0].b.x()), 0.5, slack) << beams << " beams";
    EXPECT_NEAR(std::max(doors[0].a.x(), doors[0].b.x()), 1.4, slack) << beams << " beams";
  }
}

TEST(DetectDoorsTest, NoDoorInAPlainWallOrANarrowGapOrBehindAnObstacle) {
  EXPECT_TRUE(
      DetectDoors(Cast({{{-6, 2}, {6, 2}}}, Pose2{0, 0, kPi / 2}, 0.005, 3), DoorDetectorOptions{})
          .empty());
  // A 0.4 m gap is no door.
  EXPECT_TRUE(DetectDoors(Cast({{{-4, 2}, {0.5, 2}}, {{0.9, 2}, {5, 2}}, {{-4, 5}, {5, 5}}},
                               Pose2{0.7, 0, kPi / 2}, 0.005, 4),
                          DoorDetectorOptions{})
                  .empty());
  // A box in front of the wall leaves a gap in the wall's points, but the beams
  // in it end in front of the wall: no door.
  std::vector<Wall> walls = {{{-4, 2}, {5, 2}}};
  walls.push_back({{0.5, 1.5}, {1.4, 1.5}});
  EXPECT_TRUE(
      DetectDoors(Cast(walls, Pose2{0.8, 0, kPi / 2}, 0.005, 5), DoorDetectorOptions{}).empty());
}

TEST(DoorTrackerTest, ConfirmsADoorSeenOverScansWithItsTwoEnds) {
  DoorTracker tracker;
  for (int k = 0; k < 6; ++k) {
    const LaserScan scan = Cast(WallWithDoor(), Pose2{-1.0 + 0.3 * k, 0.2 * k, kPi / 2}, 0.01, k);
    tracker.Update(scan, DetectDoors(scan, DoorDetectorOptions{}));
  }
  const std::vector<DoorTrack> doors = tracker.Confirmed();
  ASSERT_EQ(doors.size(), 1u);
  EXPECT_GE(doors[0].hits, 3);
  EXPECT_NEAR(doors[0].width, 0.9, 0.06);
  const double xa = std::min(doors[0].a.x(), doors[0].b.x());
  const double xb = std::max(doors[0].a.x(), doors[0].b.x());
  EXPECT_NEAR(xa, 0.5, 0.05);
  EXPECT_NEAR(xb, 1.4, 0.05);
}

TEST(DoorTrackerTest, TheSameDoorPassedTwiceIsKeptAsOneWithTwoPasses) {
  DoorTracker tracker;
  double t = 0;
  auto pass = [&](unsigned seed) {
    for (int k = 0; k < 6; ++k) {
      LaserScan scan =
          Cast(WallWithDoor(), Pose2{-1.0 + 0.3 * k, 0.2 * k, kPi / 2}, 0.01, seed + k);
      scan.timestamp = t;
      t += 0.2;
      tracker.Update(scan, DetectDoors(scan, DoorDetectorOptions{}));
    }
  };
  pass(1);
  // Away for two minutes (the door behind the robot: not expected, no misses),
  // then back past it.
  for (int k = 0; k < 10; ++k) {
    LaserScan away = Cast(WallWithDoor(), Pose2{0.8, 1.0, -kPi / 2}, 0.01, 50 + k);
    away.timestamp = t;
    t += 12;
    tracker.Update(away, DetectDoors(away, DoorDetectorOptions{}));
  }
  pass(100);
  const std::vector<DoorTrack> doors = tracker.Confirmed();
  ASSERT_EQ(doors.size(), 1u);
  EXPECT_EQ(doors[0].passes, 2);
  EXPECT_GE(doors[0].hits, 8);
  EXPECT_NEAR(doors[0].width, 0.9, 0.06);
}

TEST(DoorTrackerTest, OneOffGapIsDroppedWhenNotSeenAgain) {
  DoorTracker tracker;
  const LaserScan with_door = Cast(WallWithDoor(), Pose2{0.8, 0, kPi / 2}, 0.005, 1);
  tracker.Update(with_door, DetectDoors(with_door, DoorDetectorOptions{}));
  ASSERT_EQ(tracker.tracks().size(), 1u);
  // The gap closes (it was a person passing, say): the next scans see a wall.
  // 1 - 0.4 k falls below the drop level -1 at the sixth miss.
  for (int k = 0; k < 6; ++k) {
    const LaserScan plain = Cast({{{-6, 2}, {6, 2}}}, Pose2{0.8, 0, kPi / 2}, 0.005, 10 + k);
    tracker.Update(plain, DetectDoors(plain, DoorDetectorOptions{}));
  }
  EXPECT_TRUE(tracker.tracks().empty());
  EXPECT_TRUE(tracker.Confirmed().empty());
}

}  // namespace
}  // namespace somkb::cogmap
