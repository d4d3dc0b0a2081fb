// SPDX-License-Identifier: BSD-3-Clause
//
// Interpretation of every real organised frame in ../shared/data (Kinect,
// Xtion and stereo PCDs: PCL's test and tutorial data, the Object
// Segmentation Database scene; see ../shared/data/README.md): no crash, a
// floor where one is visible, walls where they are, and no cabinet fronts
// or handles invented on desks, tables and floors. Skipped (with the
// reason) when ../shared/data is absent.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include "somkb/mapping/capture.h"
#include "somkb/mapping/interpret.h"
#include "test_util.h"

namespace somkb::mapping {
namespace {

namespace fs = std::filesystem;

using test_support::SharedData;

struct RealFrame {
  const char* file;
  bool floor_visible;   // a floor is in view (and within 40 degrees of the camera's -y)
  bool wall_visible;    // a room wall is in view
  bool fronts_allowed;  // cabinets are in view: fronts may be found there
};

// Cabinets (and so fronts) are in view only in office1 (wall cabinets) and
// the region-growing frame (a drawer cabinet); the pairwise frames show a
// staircase and a shelf, where fronts and handles are not judged here. The
// milk frame's camera is 0.5 m above the floor, below the 0.7 m of a
// robot's camera that the floor search assumes, so its floor is not asked.
const RealFrame kFrames[] = {
    {"pcl/office1.pcd", true, true, true},
    {"pcl/milk_cartoon_all_small_clorox.pcd", false, false, false},
    {"pcl/table_scene_mug_stereo_textured.pcd", false, false, false},
    {"pcl/grabber_sequence/frame_20121214T142255.814212.pcd", false, false, false},
    {"pcl/grabber_sequence/frame_20121214T142256.068683.pcd", false, false, false},
    {"pcl/grabber_sequence/frame_20121214T142256.332395.pcd", false, false, false},
    {"pcl_data/region_growing_rgb_tutorial.pcd", true, false, true},
    {"pcl_data/mOSD/test55.pcd", false, false, false},
    {"pcl_data/pairwise/capture0001.pcd", true, false, true},
    {"pcl_data/pairwise/capture0002.pcd", true, false, true},
    {"pcl_data/pairwise/capture0003.pcd", true, false, true},
    {"pcl_data/pairwise/capture0004.pcd", true, false, true},
    {"pcl_data/pairwise/capture0005.pcd", true, false, true},
};

TEST(RealFramesTest, EveryRealFrameInterpretsWithSanePlanesAndNothingInvented) {
  const fs::path data = SharedData();
  if (data.empty()) GTEST_SKIP() << "../shared/data is absent (real Kinect frames)";
  int tried = 0;
  for (const RealFrame& c : kFrames) {
    const fs::path p = data / c.file;
    if (!fs::exists(p)) {
      std::printf("%s: absent, not tried\n", c.file);
      continue;
    }
    ++tried;
    auto map = test_support::InterpretPcdFrame(p);
    ASSERT_TRUE(map.ok()) << c.file << ": " << map.status().ToString();
    int walls = 0, supports = 0;
    for (const MapPlane& m : map->planes) {
      walls += m.klass == PlaneClass::kWall;
      supports += m.klass == PlaneClass::kSupport;
    }
    std::printf(
        "%s: %zu planes, floor %s, %d walls, %d supports, %zu fronts, %zu handles, %zu "
        "objects\n",
        c.file, map->planes.size(), map->floor_found ? "found" : "not found", walls, supports,
        map->fronts.size(), map->handles.size(), map->objects.size());
    EXPECT_FALSE(map->planes.empty()) << c.file;
    if (c.floor_visible) {
      EXPECT_TRUE(map->floor_found) << c.file;
    }
    if (c.wall_visible) {
      EXPECT_GT(walls, 0) << c.file;
    }
    if (!c.fronts_allowed) {
      EXPECT_TRUE(map->fronts.empty()) << c.file << ": " << map->fronts.size() << " fronts";
      EXPECT_TRUE(map->handles.empty()) << c.file << ": " << map->handles.size() << " handles";
    }
    for (const Handle3d& h : map->handles) EXPECT_GE(h.front, 0) << c.file << ": a loose handle";
  }
  if (tried == 0) GTEST_SKIP() << "no real frame of the list is in " << data;
}

// The TUM fr1 desk frames at their mocap poses: a desk, no cabinet, so no
// front or handle; the interpretation finds planes there.
TEST(RealFramesTest, TumDeskFramesGiveNoInventedFronts) {
  const fs::path data = SharedData();
  if (data.empty() || !fs::exists(data / "tum_fr1_desk"))
    GTEST_SKIP() << "../shared/data/tum_fr1_desk is absent";
  auto capture = Capture::Open((data / "tum_fr1_desk").string());
  ASSERT_TRUE(capture.ok()) << capture.status().ToString();
  const auto poses = test_support::TruePoses(*capture);
  if (!poses) GTEST_SKIP() << "tum_fr1_desk frame without ground truth";
  auto map = InterpretCapture(*capture, *poses);
  ASSERT_TRUE(map.ok()) << map.status().ToString();
  int supports = 0;
  for (const MapPlane& m : map->planes) supports += m.klass == PlaneClass::kSupport;
  std::printf(
      "tum_fr1_desk (%zu views): %zu planes, %d supports, %zu fronts, %zu handles, %zu "
      "objects\n",
      map->views, map->planes.size(), supports, map->fronts.size(), map->handles.size(),
      map->objects.size());
  EXPECT_GE(map->planes.size(), 2u);
  EXPECT_TRUE(map->fronts.empty()) << map->fronts.size() << " fronts on a desk";
  EXPECT_TRUE(map->handles.empty()) << map->handles.size() << " handles on a desk";
}

}  // namespace
}  // namespace somkb::mapping
