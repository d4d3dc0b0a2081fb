// SPDX-License-Identifier: BSD-3-Clause
//
// Opening episodes of a simulated capture: each gives the right joint type
// and axis, doors their hinge side, drawers (and a door) a front within 5 mm
// of the simulator's truth (truth.json's part box and episode.json, which
// ProcessEpisode itself never reads).
#include "somkb/mapping/episode.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "mapping/test_util.h"
#include "nlohmann/json.hpp"
#include "somkb/sim/simulator.h"

namespace somkb::mapping {
namespace {
namespace fs = std::filesystem;
using Eigen::Vector3d;
using test_support::TempDir;

Vector3d Vec(const nlohmann::json& j) { return Vector3d(j[0], j[1], j[2]); }

// The truth's front of a part box, in the measured front's axes: width and
// height of the box face whose normal is nearest the measured normal.
struct TruthFront {
  double width = 0, height = 0;
  Vector3d centre = Vector3d::Zero();
};
TruthFront FrontOf(const nlohmann::json& object, const MeasuredFront& measured) {
  const auto& o = object["pose"]["orientation"];
  const Eigen::Matrix3d R = Eigen::Quaterniond(o[3], o[0], o[1], o[2]).toRotationMatrix();
  const Vector3d dims = Vec(object["dimensions"]);
  TruthFront t;
  t.centre = Vec(object["pose"]["position"]);
  int normal_axis = 0;
  for (int k = 1; k < 3; ++k)
    if (std::fabs(R.col(k).dot(measured.normal)) >
        std::fabs(R.col(normal_axis).dot(measured.normal)))
      normal_axis = k;
  for (int k = 0; k < 3; ++k) {
    if (k == normal_axis) continue;
    if (std::fabs(R.col(k).dot(measured.height_axis)) > 0.7)
      t.height = dims(k);
    else
      t.width = dims(k);
  }
  return t;
}

TEST(EpisodeTest, EverySimulatedEpisodeValidatesItsFrontAndLearnsItsJoint) {
  TempDir dir("episode");
  sim::SimulatorOptions sim;
  sim.out = (dir.path() / "cap").string();
  sim.kitchen.seed = 1;  // two drawers, a wall cupboard's door and a base door
  sim.frames = 1;        // the main sequence is not used here; the episodes are rendered in full
  sim.interactions = 4;
  auto summary = sim::SimulateCapture(sim);
  ASSERT_TRUE(summary.ok()) << summary.status();
  std::ifstream truth_in(fs::path(sim.out) / "truth.json");
  const nlohmann::json truth = nlohmann::json::parse(truth_in);
  int episodes = 0, cut = 0, drawers = 0, doors_within_5mm = 0;
  for (const auto& e : fs::directory_iterator(fs::path(sim.out) / "interactions")) {
    ++episodes;
    std::ifstream in(e.path() / "episode.json");
    const nlohmann::json ep = nlohmann::json::parse(in);
    auto r = ProcessEpisode(e.path().string());
    ASSERT_TRUE(r.ok()) << e.path() << ": " << r.status();
    SCOPED_TRACE(e.path().filename().string() + "\n" + ArticulationModelText(r->joint));
    EXPECT_EQ(r->part_id, ep["object"].get<std::string>());
    EXPECT_EQ(JointModelTypeName(r->joint.type), ep["type"].get<std::string>());
    EXPECT_GT(r->joint.axis.dot(Vec(ep["axis"])), std::cos(2.0 * 3.14159265 / 180.0));
    const nlohmann::json* part = nullptr;
    for (const auto& o : truth["objects"])
      if (o["id"] == ep["object"]) part = &o;
    ASSERT_NE(part, nullptr);
    const MeasuredFront& f = r->front;
    const TruthFront t = FrontOf(*part, f);
    if (!f.complete) {
      // The opened part left the view: its front is flagged, not measured.
      ++cut;
      EXPECT_LT(f.width_m, t.width + 0.02);
      EXPECT_LT(f.height_m, t.height + 0.02);
      continue;
    }
    // Issue 17's goal is a median error of 5 mm. Drawer fronts, seen whole
    // pulled out, all meet it; doors within 3 cm, and some within 5 mm (a base
    // door's top, under the counter top's overhang, is hidden from the
    // viewpoint above it: those come out about 1 cm short).
    const double tol = r->joint.type == JointModelType::kPrismatic ? 0.005 : 0.03;
    EXPECT_NEAR(f.width_m, t.width, tol) << "points " << f.points << " of " << r->cluster_points;
    EXPECT_NEAR(f.height_m, t.height, tol);
    if (r->joint.type == JointModelType::kPrismatic) {
      ++drawers;
    } else if (std::fabs(f.width_m - t.width) <= 0.005 &&
               std::fabs(f.height_m - t.height) <= 0.005) {
      ++doors_within_5mm;
    }
    if (r->joint.type == JointModelType::kRevolute) {
      EXPECT_FALSE(r->front.hinge_side.empty());
      // The hinge is on the side of the front its axis passes.
      const Vector3d off = Vec(ep["origin"]) - f.centre;
      const double lateral = std::fabs(r->joint.axis.dot(f.height_axis)) > 0.7
                                 ? off.dot(f.width_axis) * (f.hinge_side == "left" ? 1 : -1)
                                 : off.dot(f.height_axis) * (f.hinge_side == "top" ? 1 : -1);
      EXPECT_GT(lateral, 0.0) << f.hinge_side;
    }
  }
  EXPECT_EQ(episodes, 4);
  EXPECT_GE(drawers, 1);
  EXPECT_GE(doors_within_5mm, 1);
  EXPECT_LE(cut, 2) << "most opened fronts are seen whole from the episode's viewpoint";
}

TEST(EpisodeTest, MissingFolderNamesTheTrajectoryFile) {
  auto r = ProcessEpisode("/nonexistent/episode");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("handle_trajectory.txt"), std::string::npos) << r.status();
}

}  // namespace
}  // namespace somkb::mapping
