// SPDX-License-Identifier: BSD-3-Clause
//
// Objects on support surfaces: a simulated kitchen's cups, plates and
// bottles on its counter and table are found with their class within a few
// centimetres; and the faster plane segmentation gives the planes and labels
// of the reference implementation on simulated views.
#include "somkb/mapping/surface_objects.h"

#include <gtest/gtest.h>

#include <cmath>

#include "mapping/planes_reference.h"
#include "somkb/mapping/capture.h"
#include "somkb/mapping/evaluate.h"
#include "somkb/mapping/evaluate_objects.h"
#include "somkb/mapping/interpret.h"
#include "test_util.h"

namespace somkb::mapping {
namespace {

TEST(SurfaceObjectsTest, SmallKitchenItemsOnCounterAndTableHaveTheirClassWithinAFewCm) {
  test_support::TempDir dir("surface_objects");
  sim::SimulatorOptions so = test_support::SmallSimOptions(dir.path() / "cap", 640, 16, 2, 0);
  auto map = test_support::SimulateAndInterpret(so);
  ASSERT_TRUE(map.ok()) << map.status().ToString();
  auto score = EvaluateObjects(*map, so.out + "/truth.json", Eigen::Isometry3d::Identity());
  ASSERT_TRUE(score.ok()) << score.status().ToString();
  ASSERT_GE(score->truth, 4) << "the small kitchen has items on its counter and table";
  for (const auto& [klass, c] : score->classes)
    std::printf("%s: truth %d found %d right %d built %d\n", klass.c_str(), c.truth, c.found,
                c.right, c.built);
  std::printf("objects: truth %d built %d matched %d right %d, position error median %.1f mm\n",
              score->truth, score->built, score->matched, score->right,
              1000 * MedianOf(score->position_errors));
  EXPECT_GE(score->matched, score->truth * 7 / 10);
  EXPECT_GE(score->matched, score->built * 8 / 10);
  EXPECT_GE(score->right, score->matched * 8 / 10);
  EXPECT_LE(MedianOf(score->position_errors), 0.03);
  EXPECT_LE(MedianOf(score->height_errors), 0.02);
  for (const SurfaceObject& o : map->objects) {
    ASSERT_GE(o.support, 0);
    ASSERT_LT(static_cast<std::size_t>(o.support), map->planes.size());
    EXPECT_EQ(map->planes[o.support].klass, PlaneClass::kSupport);
    EXPECT_GT(o.T_world_box.linear().col(2).dot(map->up), 0.99);
    EXPECT_GT(o.confidence, 0.0);
    EXPECT_LE(o.confidence, 1.0);
    EXPECT_FALSE(o.views.empty());
  }
}

TEST(SurfaceObjectsTest, RefusesBadOptions) {
  SurfaceObjectOptions o;
  o.min_height = 0.5;
  o.max_height = 0.4;
  const Status st = o.Validate();
  EXPECT_FALSE(st.ok());
  EXPECT_NE(st.ToString().find("min_height"), std::string::npos) << st.ToString();
  SemanticMap map;
  EXPECT_FALSE(FindSurfaceObjects({}, map, o).ok());
}

// Planes and labels equal the reference implementation's on simulated
// kitchen views (noise, missing depth, specular holes).
TEST(SegmentPlanesTest, SameSegmentationAsTheReferenceOnSimulatedViews) {
  test_support::TempDir dir("planes_reference");
  sim::SimulatorOptions so = test_support::SmallSimOptions(dir.path() / "cap", 640, 3, 4, 0);
  auto capture = test_support::SimulateAndOpen(so);
  ASSERT_TRUE(capture.ok()) << capture.status().ToString();
  for (std::size_t i = 0; i < capture->size(); ++i) {
    auto view = capture->LoadView(i);
    ASSERT_TRUE(view.ok()) << view.status().ToString();
    auto fast = SegmentPlanes(*view);
    auto ref = test_support::SegmentPlanesReference(*view);
    ASSERT_TRUE(fast.ok() && ref.ok());
    ASSERT_GE(ref->planes.size(), 3u) << "view " << i;
    ASSERT_EQ(fast->planes.size(), ref->planes.size()) << "view " << i;
    for (std::size_t k = 0; k < ref->planes.size(); ++k) {
      const ViewPlane& a = fast->planes[k];
      const ViewPlane& b = ref->planes[k];
      EXPECT_NEAR(a.pixels, b.pixels, 2 + b.pixels / 1000) << "view " << i << " plane " << k;
      EXPECT_EQ(a.cells, b.cells) << "view " << i << " plane " << k;
      EXPECT_GT(a.fit.normal.dot(b.fit.normal), std::cos(0.05 * M_PI / 180)) << "plane " << k;
      EXPECT_NEAR(a.fit.d, b.fit.d, 1e-4) << "view " << i << " plane " << k;
    }
    std::size_t same = 0;
    for (std::size_t p = 0; p < ref->labels.size(); ++p) same += fast->labels[p] == ref->labels[p];
    EXPECT_GE(same, ref->labels.size() - ref->labels.size() / 1000) << "view " << i;
  }
}

}  // namespace
}  // namespace somkb::mapping
