// SPDX-License-Identifier: BSD-3-Clause
//
// Interpretation tests: plane segmentation on a constructed view, a small
// simulated kitchen scored against its truth, and real Kinect frames from
// ../shared/data (skipped when absent) that must give a floor where one is
// visible and no invented handles.
#include "somkb/mapping/interpret.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "somkb/mapping/capture.h"
#include "somkb/mapping/evaluate.h"
#include "somkb/mapping/import.h"
#include "test_util.h"

namespace somkb::mapping {
namespace {

namespace fs = std::filesystem;

// A level camera 0.6 m above a floor, 2 m before a wall (camera frame: y down).
View FloorAndWall(int w, int h) {
  View v;
  v.width = w;
  v.height = h;
  const CameraIntrinsics K;
  for (int r = 0; r < h; ++r) {
    for (int c = 0; c < w; ++c) {
      const Eigen::Vector3d dir((c - K.cx) / K.fx, (r - K.cy) / K.fy, 1.0);
      double t = 2.0;                                           // wall z = 2
      if (dir.y() > 0 && 0.6 / dir.y() < t) t = 0.6 / dir.y();  // floor y = 0.6
      // A little deterministic noise (mm).
      const double noise = 0.001 * std::sin(0.7 * r + 1.3 * c);
      v.points.push_back((dir * t * (1.0 + noise / t)).cast<float>());
    }
  }
  return v;
}

TEST(SegmentPlanesTest, FindsFloorAndWallOfAConstructedView) {
  const View v = FloorAndWall(640, 480);
  auto seg = SegmentPlanes(v);
  ASSERT_TRUE(seg.ok()) << seg.status().ToString();
  ASSERT_GE(seg->planes.size(), 2u);
  int floor = -1, wall = -1;
  for (std::size_t i = 0; i < seg->planes.size(); ++i) {
    const auto& f = seg->planes[i].fit;
    if (f.normal.dot(Eigen::Vector3d(0, -1, 0)) > 0.99) floor = static_cast<int>(i);
    if (f.normal.dot(Eigen::Vector3d(0, 0, -1)) > 0.99) wall = static_cast<int>(i);
  }
  ASSERT_GE(floor, 0);
  ASSERT_GE(wall, 0);
  EXPECT_NEAR(seg->planes[floor].fit.d, 0.6, 0.01);
  EXPECT_NEAR(seg->planes[wall].fit.d, 2.0, 0.01);
  EXPECT_GT(seg->planes[floor].pixels + seg->planes[wall].pixels, 0.95 * 640 * 480);
}

TEST(SegmentPlanesTest, RefusesAnUnorganisedView) {
  View v;
  v.points.resize(10, Eigen::Vector3f(0, 0, 1));
  EXPECT_FALSE(SegmentPlanes(v).ok());
}

TEST(PointMomentsTest, TransformedEqualsMomentsOfMovedPoints) {
  PointMoments a, b;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.rotate(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()));
  T.translation() = Eigen::Vector3d(0.5, -1, 2);
  for (int i = 0; i < 20; ++i) {
    const Eigen::Vector3d p(std::sin(i), std::cos(2 * i), 0.1 * i);
    a.Add(p);
    b.Add(T * p);
  }
  const PointMoments t = a.Transformed(T);
  EXPECT_LT((t.sum - b.sum).norm(), 1e-9);
  EXPECT_LT((t.outer - b.outer).norm(), 1e-9);
}

// A small kitchen (3 base cabinets and their wall cupboards), 16 frames,
// interpreted at the true poses. The goal (issue 16) is every front and
// handle; these bounds are what the interpretation reaches today (6/10
// fronts, 9/10 handles on this kitchen) so that a regression fails.
TEST(InterpretTest, SmallKitchenFrontsAndHandlesMatchTheTruth) {
  test_support::TempDir dir("interpret_small");
  sim::SimulatorOptions so = test_support::SmallSimOptions(dir.path() / "cap", 640, 16, 3, 0);
  auto map = test_support::SimulateAndInterpret(so);
  ASSERT_TRUE(map.ok()) << map.status().ToString();
  EXPECT_TRUE(map->floor_found);
  EXPECT_GT(map->up.z(), 0.999);
  auto score = EvaluateInterpretation(*map, so.out + "/truth.json", Eigen::Isometry3d::Identity());
  ASSERT_TRUE(score.ok()) << score.status().ToString();
  EXPECT_GE(score->matched_fronts, score->truth_fronts / 2);
  EXPECT_GE(score->matched_fronts, score->built_fronts / 2);
  EXPECT_GE(score->matched_handles, score->truth_handles * 8 / 10);
  EXPECT_GE(score->matched_handles, score->built_handles * 7 / 10);
  EXPECT_LE(MedianOf(score->front_size_errors), 0.01);
  EXPECT_LE(MedianOf(score->handle_position_errors), 0.01);
  EXPECT_EQ(score->class_right, score->matched_fronts);
}

// The same kitchen at the poses its import registers (not the truth): a few
// mm of registration error must not cost the fronts (issue 16: the views are
// aligned on each front plane's gaps before voting). Scored through the
// trajectory alignment, as `somkb evaluate` does.
TEST(InterpretTest, SmallKitchenFrontsAtTheImportsPoses) {
  test_support::TempDir dir("interpret_import");
  sim::SimulatorOptions so = test_support::SmallSimOptions(dir.path() / "cap", 640, 16, 3, 0);
  auto capture = test_support::SimulateAndOpen(so);
  ASSERT_TRUE(capture.ok()) << capture.status().ToString();
  ImportOptions io;
  io.interpret = false;  // interpreted below, once
  auto imp = ImportCapture(so.out, io);
  ASSERT_TRUE(imp.ok()) << imp.status().ToString();
  const auto truth = test_support::TruePoses(*capture);
  ASSERT_TRUE(truth.has_value());
  auto map = InterpretCapture(*capture, imp->poses);
  ASSERT_TRUE(map.ok()) << map.status().ToString();
  auto T = AlignTrajectory(imp->poses, *truth);
  ASSERT_TRUE(T.ok()) << T.status().ToString();
  auto score = EvaluateInterpretation(*map, so.out + "/truth.json", *T);
  ASSERT_TRUE(score.ok()) << score.status().ToString();
  EXPECT_GE(score->matched_fronts, score->truth_fronts / 2);
  // Main's registration reaches 6 of 10 built fronts matched here (true
  // poses: the same bound as above).
  EXPECT_GE(score->matched_fronts, score->built_fronts / 2);
  EXPECT_GE(score->matched_handles, score->truth_handles * 7 / 10);
  EXPECT_LE(MedianOf(score->front_size_errors), 0.01);
}

using test_support::SharedData;

// Real Kinect frames: no crash, a floor where one is visible, no handles invented.
TEST(InterpretTest, RealPcdFramesGiveAFloorAndNoInventedHandles) {
  const fs::path data = SharedData();
  if (data.empty()) GTEST_SKIP() << "../shared/data is absent (real Kinect frames)";
  struct Case {
    const char* file;
    bool floor_visible;
  };
  const Case cases[] = {{"pcl/office1.pcd", true}};
  for (const Case& c : cases) {
    const fs::path p = data / c.file;
    if (!fs::exists(p)) GTEST_SKIP() << p << " is absent";
    auto map = test_support::InterpretPcdFrame(p);
    ASSERT_TRUE(map.ok()) << c.file << ": " << map.status().ToString();
    if (c.floor_visible) {
      EXPECT_TRUE(map->floor_found) << c.file;
    }
    EXPECT_TRUE(map->handles.empty()) << c.file << ": " << map->handles.size() << " handles";
    EXPECT_TRUE(map->fronts.empty()) << c.file;
  }
}

// PCL's region-growing tutorial frame: a floor, an office chair, a pack of
// bottles, a door far behind, and a drawer cabinet at the left edge whose
// fronts face the room. Fronts and handles may be found on that cabinet
// only (left of image column 110, above row 235: its drawers and their two
// visible bars), never on the chair, the bottles, the door or the walls. The
// camera looks 32 degrees down onto the floor, so the floor's normal is the up.
TEST(InterpretTest, RealRegionGrowingFrameGivesNoInventedHandles) {
  const fs::path data = SharedData();
  const fs::path p = data / "pcl_data" / "region_growing_rgb_tutorial.pcd";
  if (data.empty() || !fs::exists(p)) GTEST_SKIP() << p << " is absent (real Kinect frame)";
  auto map = test_support::InterpretPcdFrame(p);
  ASSERT_TRUE(map.ok()) << map.status().ToString();
  EXPECT_TRUE(map->floor_found);
  const CameraIntrinsics K;  // the frame is a Kinect's at its default intrinsics
  auto on_cabinet = [&](const Eigen::Vector3d& c) {
    return c.z() > 0 && K.fx * c.x() / c.z() + K.cx < 110 && K.fy * c.y() / c.z() + K.cy < 235;
  };
  for (const Handle3d& h : map->handles) {
    EXPECT_TRUE(on_cabinet(h.position))
        << "a handle off the drawer cabinet at " << h.position.transpose();
    EXPECT_GE(h.front, 0);
  }
  for (const Front& f : map->fronts)
    EXPECT_TRUE(on_cabinet(f.T_world_front.translation()))
        << "a front off the drawer cabinet at " << f.T_world_front.translation().transpose();
}

TEST(InterpretTest, RealTumDeskFramesGiveNoInventedHandles) {
  const fs::path data = SharedData();
  if (data.empty() || !fs::exists(data / "tum_fr1_desk"))
    GTEST_SKIP() << "../shared/data/tum_fr1_desk is absent";
  CaptureOptions co;
  co.max_frames = 8;
  co.frame_stride = 5;
  auto capture = Capture::Open((data / "tum_fr1_desk").string(), co);
  ASSERT_TRUE(capture.ok()) << capture.status().ToString();
  const auto poses = test_support::TruePoses(*capture);
  if (!poses) GTEST_SKIP() << "tum_fr1_desk frame without ground truth";
  auto map = InterpretCapture(*capture, *poses);
  ASSERT_TRUE(map.ok()) << map.status().ToString();
  EXPECT_FALSE(map->planes.empty());
  EXPECT_TRUE(map->handles.empty()) << map->handles.size() << " handles on a desk";
}

}  // namespace
}  // namespace somkb::mapping
