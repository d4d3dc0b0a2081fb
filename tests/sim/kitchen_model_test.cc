// SPDX-License-Identifier: BSD-3-Clause
//
// The procedural kitchen: its furniture, parts, joints and handles.
#include "somkb/sim/kitchen_model.h"

#include <gtest/gtest.h>

#include <map>
#include <set>
#include <string>

namespace somkb::sim {
namespace {

using Eigen::Vector3d;

std::map<std::string, int> CountClasses(const Kitchen& k) {
  std::map<std::string, int> count;
  for (const KitchenObject& o : k.objects) ++count[o.klass];
  return count;
}

TEST(SimKitchen, HasTheFurnitureAppliancesAndItemsOfAKitchen) {
  for (uint64_t seed : {1u, 2u, 3u, 42u}) {
    KitchenOptions options;
    options.seed = seed;
    options.cabinets = 4;
    auto k = GenerateKitchen(options);
    ASSERT_TRUE(k.ok()) << k.status();
    auto count = CountClasses(*k);
    EXPECT_EQ(count["Refrigerator"], 1);
    EXPECT_EQ(count["Oven"], 1);
    EXPECT_EQ(count["Dishwasher"], 1);
    EXPECT_EQ(count["Sink"], 1);
    EXPECT_EQ(count["CounterTop"], 1);
    EXPECT_EQ(count["KitchenTable"], 1);
    EXPECT_EQ(count["WallOfAConstruction"], 4);
    EXPECT_EQ(count["FloorInAConstruction"], 1);
    EXPECT_EQ(count["CeilingInAConstruction"], 1);
    // 4 base cupboards and a wall cupboard over each base unit but the oven (5).
    EXPECT_EQ(count["Cupboard"], 4 + 4 + 1);
    EXPECT_GT(count["Cup"] + count["DinnerPlate"] + count["Bottle"], 4);
    EXPECT_EQ(count["Handle"], static_cast<int>(k->handles.size()));
    // Every door and drawer has one handle and one joint of the right kind.
    for (size_t i = 0; i < k->objects.size(); ++i) {
      const KitchenObject& o = k->objects[i];
      if (o.klass != "Door" && o.klass != "Drawer") continue;
      ASSERT_GE(o.joint, 0) << o.id;
      EXPECT_EQ(k->joints[o.joint].type,
                o.klass == "Door" ? JointType::kRevolute : JointType::kPrismatic)
          << o.id;
      EXPECT_EQ(k->joints[o.joint].child, static_cast<int>(i));
      int handles = 0;
      for (const Handle& h : k->handles) handles += h.attached_to == static_cast<int>(i);
      EXPECT_EQ(handles, 1) << o.id;
    }
  }
}

TEST(SimKitchen, HandlesHaveRealisticSizesAndHeights) {
  KitchenOptions options;
  options.seed = 11;
  options.cabinets = 8;
  auto k = GenerateKitchen(options);
  ASSERT_TRUE(k.ok());
  int specular = 0, diffuse = 0, bars = 0, knobs = 0;
  for (const Handle& h : k->handles) {
    const KitchenObject& o = k->objects[h.object];
    (h.specular ? specular : diffuse)++;
    const double z = o.pose.translation().z();
    EXPECT_GT(z, 0.15) << o.id;
    EXPECT_LT(z, 2.1) << o.id;
    const KitchenObject& part = k->objects[h.attached_to];
    EXPECT_GE(o.pose.translation().y() - 0.5 * o.dimensions.y(),
              part.pose.translation().y() + 0.5 * part.dimensions.y() - 0.003)
        << o.id << " is not on the front of " << part.id;
    if (h.kind == HandleKind::kBar) {
      ++bars;
      const double length = h.vertical ? o.dimensions.z() : o.dimensions.x();
      EXPECT_GE(length, 0.10 - 1e-9) << o.id;
      EXPECT_LE(length, 0.30 + 1e-9) << o.id;
    } else {
      ++knobs;
      EXPECT_LT(o.dimensions.maxCoeff(), 0.05) << o.id;
    }
    // Every handle's primitives share its specular flag.
    for (const Primitive& p : k->primitives)
      if (p.object == h.object) {
        EXPECT_EQ(p.material.specular, h.specular) << o.id;
      }
  }
  EXPECT_GT(specular, 0);
  EXPECT_GT(diffuse, 0);
  EXPECT_GT(bars, 0);
  (void)knobs;
}

TEST(SimKitchen, OpeningADoorSwingsItsHandleAboutTheHinge) {
  auto k = GenerateKitchen(KitchenOptions());
  ASSERT_TRUE(k.ok());
  bool door_checked = false, drawer_checked = false;
  for (const Handle& h : k->handles) {
    const int part = h.attached_to;
    const Joint& j = k->joints[k->objects[part].joint];
    std::vector<double> q(k->joints.size(), 0.0);
    q[k->objects[part].joint] = j.type == JointType::kRevolute ? M_PI / 2 : 0.3;
    const Vector3d closed = k->ObjectPose(h.object, {}).translation();
    const Vector3d open = k->ObjectPose(h.object, q).translation();
    if (j.type == JointType::kRevolute) {
      // Same distance from the axis, turned by 90 degrees about it, and in
      // front of the carcass (doors open outwards, into the room).
      auto radial = [&](const Vector3d& p) {
        Vector3d r = p - j.origin;
        return Vector3d(r - r.dot(j.axis) * j.axis);
      };
      EXPECT_NEAR(radial(closed).norm(), radial(open).norm(), 1e-9);
      EXPECT_NEAR(radial(closed).dot(radial(open)), 0.0, 1e-9);
      EXPECT_GT(open.y(), closed.y() + 0.05);
      door_checked = true;
    } else {
      EXPECT_NEAR((open - closed - 0.3 * Vector3d::UnitY()).norm(), 0.0, 1e-9);
      drawer_checked = true;
    }
  }
  EXPECT_TRUE(door_checked);
  EXPECT_TRUE(drawer_checked || CountClasses(*k)["Drawer"] == 0);
  // Items in a drawer move with it.
  for (size_t i = 0; i < k->objects.size(); ++i) {
    const KitchenObject& o = k->objects[i];
    if (o.parent < 0 || k->objects[o.parent].klass != "Drawer") continue;
    std::vector<double> q(k->joints.size(), 0.0);
    q[k->objects[o.parent].joint] = 0.2;
    EXPECT_NEAR(k->ObjectPose(static_cast<int>(i), q).translation().y() - o.pose.translation().y(),
                0.2, 1e-9);
  }
}

TEST(SimKitchen, SameSeedSameKitchenAndIdsAreUnique) {
  KitchenOptions options;
  options.seed = 5;
  auto a = GenerateKitchen(options), b = GenerateKitchen(options);
  ASSERT_TRUE(a.ok() && b.ok());
  ASSERT_EQ(a->primitives.size(), b->primitives.size());
  for (size_t i = 0; i < a->primitives.size(); ++i)
    EXPECT_TRUE(a->primitives[i].pose.isApprox(b->primitives[i].pose, 0.0));
  std::set<std::string> ids;
  for (const KitchenObject& o : a->objects) EXPECT_TRUE(ids.insert(o.id).second) << o.id;
  for (const Joint& j : a->joints) EXPECT_TRUE(ids.insert(j.id).second) << j.id;
  options.seed = 6;
  auto c = GenerateKitchen(options);
  ASSERT_TRUE(c.ok());
  bool differs = c->primitives.size() != a->primitives.size();
  for (size_t i = 0; !differs && i < a->primitives.size(); ++i)
    differs = !a->primitives[i].pose.isApprox(c->primitives[i].pose, 1e-12);
  EXPECT_TRUE(differs);
}

TEST(SimKitchen, BadKnobsNameTheField) {
  KitchenOptions options;
  options.cabinets = 0;
  auto r = GenerateKitchen(options);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(r.status().message().find("cabinets"), std::string::npos);
  options = KitchenOptions();
  options.room_depth = -2;
  r = GenerateKitchen(options);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("room_depth"), std::string::npos);
  options = KitchenOptions();
  options.room_width = 1.5;
  r = GenerateKitchen(options);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("--room-width"), std::string::npos);
}

}  // namespace
}  // namespace somkb::sim
