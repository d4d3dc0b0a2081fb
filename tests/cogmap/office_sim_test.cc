// SPDX-License-Identifier: BSD-3-Clause
#include "somkb/cogmap/office_sim.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "somkb/cogmap/carmen_log.h"
#include "somkb/cogmap/map_image.h"

namespace somkb::cogmap {
namespace {

namespace fs = std::filesystem;

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(OfficeSimTest, SameSeedSameRunAndRoomsHoldTheirObjects) {
  const OfficeFloor f = MakeOfficeFloor(4, 0);
  ASSERT_GE(f.places.size(), 6u);  // the corridor and 5 to 8 rooms
  ASSERT_LE(f.places.size(), 9u);
  EXPECT_EQ(f.doors.size(), f.places.size() - 1);
  for (const SimDoor& d : f.doors) {
    EXPECT_GE(d.width, 0.8);
    EXPECT_LE(d.width, 1.0);
  }
  for (const SimObject& o : f.objects) {
    const SimPlace& p = f.places[o.place];
    EXPECT_TRUE(o.position.x() > p.min.x() && o.position.x() < p.max.x() &&
                o.position.y() > p.min.y() && o.position.y() < p.max.y())
        << o.type << " outside " << p.id;
  }
  SimOptions o;
  o.seed = 4;
  const SimRun a = SimulateRun(f, o), b = SimulateRun(f, o);
  ASSERT_EQ(a.scans.size(), b.scans.size());
  EXPECT_EQ(a.scans[100].ranges, b.scans[100].ranges);
  ASSERT_EQ(a.detections.size(), b.detections.size());
  EXPECT_FALSE(a.detections.empty());
  // Both passes: every room's first visit, then revisits.
  int first = 0, again = 0;
  for (const SimVisit& v : a.visits) {
    if (v.place == 0) continue;
    (v.first ? first : again) += 1;
  }
  EXPECT_EQ(first, static_cast<int>(f.places.size()) - 1);
  EXPECT_EQ(again, static_cast<int>(f.places.size()) - 1 - o.novel_rooms);
}

TEST(OfficeSimTest, WrittenRunReadsBack) {
  const fs::path dir = fs::temp_directory_path() / "somkb_cogmap_sim";
  fs::remove_all(dir);
  SimOptions o;
  o.seed = 2;
  o.rooms = 3;
  const SimRun run = SimulateRun(MakeOfficeFloor(2, 3), o);
  ASSERT_TRUE(WriteRun(run, LearnConcepts(100, 2), dir.string()).ok());
  Result<CarmenLog> log = ReadCarmenLog((dir / "log.carmen").string());
  ASSERT_TRUE(log.ok()) << log.status();
  EXPECT_EQ(log->scans.size(), run.scans.size());
  Eigen::Isometry3d mount;
  Result<std::vector<ObjectDetection>> det =
      ReadDetections((dir / "detections.txt").string(), &mount);
  ASSERT_TRUE(det.ok()) << det.status();
  ASSERT_EQ(det->size(), run.detections.size());
  EXPECT_NEAR(((*det)[0].p_camera - run.detections[0].p_camera).norm(), 0, 1e-6);
  EXPECT_NEAR((mount.matrix() - run.mount.matrix()).norm(), 0, 1e-5);
  const std::string truth = Slurp(dir / "truth.json");
  EXPECT_NE(truth.find("\"places\""), std::string::npos);
  EXPECT_NE(truth.find("\"between\": [\"C\", \"R1\"]"), std::string::npos);
  Result<PlaceConcepts> c = PlaceConcepts::Parse(Slurp(dir / "concepts.txt"), "concepts.txt");
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(c->Places("corridor"), 2);
  // A bad detection line names its line.
  std::ofstream(dir / "bad.txt") << "# x\nDETECTION 1 mug 0 0 1\n";
  Result<std::vector<ObjectDetection>> bad = ReadDetections((dir / "bad.txt").string(), &mount);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("bad.txt:2"), std::string::npos) << bad.status();
}

TEST(MapImageTest, PngOfTheGridHasItsSizeAndSignature) {
  SimOptions o;
  o.seed = 1;
  o.rooms = 2;
  o.second_pass = false;
  o.novel_rooms = 0;
  const SimRun run = SimulateRun(MakeOfficeFloor(1, 2), o);
  const OccupancyGrid grid = OccupancyGrid::FromScans(run.scans);
  EXPECT_GT(grid.width(), 100);
  // A wall cell is occupied, the corridor centre free.
  // The corridor's end wall (x = 0) is occupied, its middle free.
  const Eigen::Vector2i wall = grid.Cell(Eigen::Vector2d(0.0, 0.3));
  const Eigen::Vector2i free = grid.Cell(Eigen::Vector2d(1.0, 0.0));
  float wall_max = -10;
  for (int dx = -1; dx <= 1; ++dx) wall_max = std::max(wall_max, grid.at(wall.x() + dx, wall.y()));
  EXPECT_GT(wall_max, 0);
  EXPECT_LT(grid.at(free.x(), free.y()), 0);
  CogMapper mapper(MapperOptions{}, nullptr);
  for (const LaserScan& s : run.scans) mapper.AddScan(s);
  mapper.Finish();
  const fs::path png = fs::temp_directory_path() / "somkb_cogmap_test.png";
  ASSERT_TRUE(
      WritePng(png.string(), RenderPlaceGraph(grid, mapper), grid.width(), grid.height()).ok());
  const std::string bytes = Slurp(png);
  ASSERT_GT(bytes.size(), 33u);
  EXPECT_EQ(bytes.substr(1, 3), "PNG");
  const auto be32 = [&](size_t at) {
    return (static_cast<uint32_t>(static_cast<uint8_t>(bytes[at])) << 24) |
           (static_cast<uint32_t>(static_cast<uint8_t>(bytes[at + 1])) << 16) |
           (static_cast<uint32_t>(static_cast<uint8_t>(bytes[at + 2])) << 8) |
           static_cast<uint8_t>(bytes[at + 3]);
  };
  EXPECT_EQ(be32(16), static_cast<uint32_t>(grid.width()));
  EXPECT_EQ(be32(20), static_cast<uint32_t>(grid.height()));
}

}  // namespace
}  // namespace somkb::cogmap
