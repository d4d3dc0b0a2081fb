// SPDX-License-Identifier: BSD-3-Clause
#include "somkb/cogmap/carmen_log.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <numbers>

namespace somkb::cogmap {
namespace {

namespace fs = std::filesystem;

fs::path TempFile(const std::string& name, const std::string& text) {
  const fs::path p = fs::temp_directory_path() / ("somkb_cogmap_" + name);
  std::ofstream(p) << text;
  return p;
}

TEST(CarmenLogTest, ReadsFlaserAndSkipsOtherLines) {
  const fs::path p = TempFile("ok.log",
                              "# a comment\n"
                              "PARAM robot_front_laser_max 81.9\n"
                              "ODOM 0 0 0 0 0 0 1.0 host 1.0\n"
                              "FLASER 3 1.0 2.0 81.9 0.5 -0.5 1.57 0.5 -0.5 1.57 12.5 host 12.6\n"
                              "\n"
                              "NEFF 1 2 3\n");
  Result<CarmenLog> log = ReadCarmenLog(p.string());
  ASSERT_TRUE(log.ok()) << log.status();
  ASSERT_EQ(log->scans.size(), 1u);
  const LaserScan& s = log->scans[0];
  EXPECT_EQ(s.ranges.size(), 3u);
  EXPECT_DOUBLE_EQ(s.pose.x, 0.5);
  EXPECT_DOUBLE_EQ(s.pose.theta, 1.57);
  EXPECT_DOUBLE_EQ(s.timestamp, 12.5);
  EXPECT_NEAR(s.angle_min, -std::numbers::pi / 2, 1e-12);
  EXPECT_FALSE(s.Valid(2));  // 81.9 m: no return
  EXPECT_EQ(log->odom_lines, 1);
  EXPECT_EQ(log->other_lines, 2);
  EXPECT_EQ(log->comment_lines, 2);
}

TEST(CarmenLogTest, BadLineNamesFileAndLine) {
  const fs::path p = TempFile("bad.log",
                              "FLASER 2 1.0 2.0 0 0 0 0 0 0 1.0 h 1.0\n"
                              "# fine\n"
                              "FLASER 3 1.0 2.0 0 0 0\n");
  Result<CarmenLog> log = ReadCarmenLog(p.string());
  ASSERT_FALSE(log.ok());
  EXPECT_NE(log.status().message().find(p.string() + ":3"), std::string::npos) << log.status();
  const fs::path q = TempFile("nan.log", "FLASER 2 1.0 abc 0 0 0 0 0 0 1.0 h 1.0\n");
  Result<CarmenLog> log2 = ReadCarmenLog(q.string());
  ASSERT_FALSE(log2.ok());
  EXPECT_NE(log2.status().message().find(":1: FLASER range 2"), std::string::npos) << log2.status();
  EXPECT_FALSE(ReadCarmenLog("/nonexistent/x.log").ok());
}

TEST(CarmenLogTest, FormatParsesBack) {
  LaserScan s;
  s.pose = {1.5, -2.25, 0.5};
  s.timestamp = 3.25;
  s.angle_min = -std::numbers::pi / 2;
  s.angle_increment = std::numbers::pi / 180;
  s.ranges = std::vector<float>(181, 2.5f);
  s.ranges[7] = 100.0f;  // no return
  Result<LaserScan> back = ParseFlaserLine(FormatFlaser(s), "x:1");
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->ranges.size(), 181u);
  EXPECT_NEAR(back->ranges[0], 2.5, 1e-6);
  EXPECT_FALSE(back->Valid(7));
  EXPECT_NEAR(back->pose.y, -2.25, 1e-6);
  EXPECT_NEAR(back->timestamp, 3.25, 1e-6);
}

// Every shared CARMEN log reads without error, with the scan counts of
// ../shared/data/README.md; freiburg-079 is read gzip-compressed.
TEST(CarmenLogTest, EverySharedLogReads) {
  const fs::path dir = fs::path(SOMKB_SHARED_DIR) / "data" / "laser_carmen";
  if (!fs::exists(dir)) GTEST_SKIP() << dir << " is absent (the shared data is not mounted)";
  const std::vector<std::tuple<std::string, size_t, size_t>> logs = {
      {"intel-corrected.log", 910, 180},
      {"freiburg-101-corrected.log", 292, 360},
      {"freiburg-079-corrected.log.gz", 4791, 360},
      {"aces-corrected.log", 440, 180},
      {"csail-corrected.log", 406, 361}};
  for (const auto& [name, scans, beams] : logs) {
    Result<CarmenLog> log = ReadCarmenLog((dir / name).string());
    ASSERT_TRUE(log.ok()) << log.status();
    EXPECT_EQ(log->scans.size(), scans) << name;
    ASSERT_FALSE(log->scans.empty()) << name;
    EXPECT_EQ(log->scans[0].ranges.size(), beams) << name;
  }
}

}  // namespace
}  // namespace somkb::cogmap
