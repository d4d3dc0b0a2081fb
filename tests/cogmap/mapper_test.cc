// SPDX-License-Identifier: BSD-3-Clause
#include "somkb/cogmap/mapper.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>

#include "somkb/cogmap/office_sim.h"

namespace somkb::cogmap {
namespace {

// Runs the mapper over a simulated run in time order.
void Drive(const SimRun& run, CogMapper* mapper) {
  size_t k = 0;
  for (const LaserScan& s : run.scans) {
    mapper->AddScan(s);
    while (k < run.detections.size() && run.detections[k].timestamp <= s.timestamp + 1e-9) {
      mapper->AddDetection(run.detections[k++]);
    }
  }
  mapper->Finish();
}

TEST(CogMapperTest, SimulatedFloorGivesOnePlacePerRoomJoinedByItsDoor) {
  const OfficeFloor floor = MakeOfficeFloor(3, 5);
  SimOptions o;
  o.seed = 3;
  const SimRun run = SimulateRun(floor, o);
  const PlaceConcepts concepts = LearnConcepts(1000, 10);
  CogMapper mapper(MapperOptions{}, &concepts);
  Drive(run, &mapper);
  EXPECT_EQ(mapper.scans(), static_cast<int>(run.scans.size()));
  // Every door of the floor was crossed and is in the map, near its truth.
  for (const SimDoor& truth : floor.doors) {
    const Eigen::Vector2d c = 0.5 * (truth.a + truth.b);
    const auto it = std::find_if(mapper.doors().begin(), mapper.doors().end(),
                                 [&](const Door& d) { return (d.Centre() - c).norm() < 0.3; });
    ASSERT_NE(it, mapper.doors().end()) << truth.id << " not found";
    EXPECT_NEAR(it->width, truth.width, 0.12) << truth.id;
    EXPECT_GE(it->places[0], 0) << truth.id;
    EXPECT_GE(it->places[1], 0) << truth.id;
  }
  // Each room's door leads to its own place; the corridor is one place, re-entered.
  std::map<int, int> room_of_place;
  for (const SimDoor& truth : floor.doors) {
    const Eigen::Vector2d c = 0.5 * (truth.a + truth.b);
    for (const Door& d : mapper.doors()) {
      if ((d.Centre() - c).norm() > 0.3) continue;
      const Eigen::Vector2d inside =
          c + Eigen::Vector2d(0, floor.places[truth.between[1]].min.y() > 0 ? 1 : -1);
      const int room_place = d.places[d.SideOf(inside)];
      const int corridor_place = d.places[1 - d.SideOf(inside)];
      EXPECT_EQ(corridor_place, mapper.visits().front().place) << truth.id;
      EXPECT_EQ(room_of_place.count(room_place), 0u) << truth.id << " shares a place";
      room_of_place[room_place] = truth.between[1];
    }
  }
  EXPECT_EQ(room_of_place.size(), floor.doors.size());
  EXPECT_EQ(mapper.places().size(), floor.places.size());
}

TEST(CogMapperTest, RevisitedRoomsAreReenteredAndUpdated) {
  const OfficeFloor floor = MakeOfficeFloor(5, 4);
  SimOptions o;
  o.seed = 5;
  const SimRun run = SimulateRun(floor, o);
  const PlaceConcepts concepts = LearnConcepts(1000, 10);
  CogMapper mapper(MapperOptions{}, &concepts);
  Drive(run, &mapper);
  int reentered_rooms = 0;
  for (const VisitRecord& v : mapper.visits()) {
    if (v.outcome == "re-entered" && v.door >= 0 && v.objects >= 3) ++reentered_rooms;
  }
  EXPECT_GE(reentered_rooms, 2);  // rooms of the first pass, seen again on the second
  for (const Place& p : mapper.places()) {
    if (p.id == mapper.visits().front().place) continue;
    EXPECT_GE(p.visits, 1);
    EXPECT_FALSE(p.objects.empty()) << "place " << p.id;
  }
}
}  // namespace
}  // namespace somkb::cogmap
