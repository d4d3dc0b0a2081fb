// SPDX-License-Identifier: BSD-3-Clause
//
// Opening episodes recorded in the KB: the drawer, its cupboard, joint and
// trajectory as KnowRob's maps encode them; a cup perceived at the drawer's
// centre is in_ContGeneric of it; a second observation of the same part
// confirms it instead of minting a new one.
#include "somkb/mapping/episode_kb.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "mapping/test_util.h"
#include "somkb/reason/knowledge_base.h"
#include "somkb/sim/simulator.h"
#include "somkb/som/writer.h"

namespace somkb::mapping {
namespace {
namespace fs = std::filesystem;
using test_support::TempDir;

std::string Quoted(const std::string& iri) { return "'" + iri + "'"; }

// The first complete drawer episode of a small simulated kitchen.
struct DrawerEpisode {
  TempDir dir{"episode_kb"};
  std::optional<EpisodeResult> result;
  std::string error;
  DrawerEpisode() {
    sim::SimulatorOptions sim;
    sim.out = (dir.path() / "cap").string();
    sim.kitchen.seed = 3;
    sim.frames = 1;
    sim.interactions = 4;
    auto summary = sim::SimulateCapture(sim);
    if (!summary.ok()) {
      error = summary.status().message();
      return;
    }
    for (const auto& e : fs::directory_iterator(fs::path(sim.out) / "interactions")) {
      auto r = ProcessEpisode(e.path().string());
      if (r.ok() && r->joint.type == JointModelType::kPrismatic && r->front.complete) {
        result = *r;
        return;
      }
    }
    error = "no complete drawer episode among the simulated interactions";
  }
};

const DrawerEpisode& Episode() {
  static const DrawerEpisode* episode = new DrawerEpisode();
  return *episode;
}

TEST(EpisodeKbTest, DrawerJointTrajectoryAndContainment) {
  const DrawerEpisode& ep = Episode();
  ASSERT_TRUE(ep.result.has_value()) << ep.error;
  auto kb = reason::KnowledgeBase::OpenMemory();
  ASSERT_TRUE(kb.ok()) << kb.status();
  auto rec = RecordEpisode(**kb, *ep.result);
  ASSERT_TRUE(rec.ok()) << rec.status();
  EXPECT_FALSE(rec->reused);
  const std::string part = Quoted(rec->part_iri);

  auto typed = (*kb)->AskAll("rdfs_individual_of(" + part + ", knowrob:'Drawer')");
  ASSERT_TRUE(typed.ok()) << typed.status();
  EXPECT_EQ(typed->size(), 1u);
  auto whole = (*kb)->AskAll("rdf_has(C, knowrob:properPhysicalParts, " + part +
                             "), rdfs_individual_of(C, knowrob:'Cupboard')");
  ASSERT_TRUE(whole.ok()) << whole.status();
  ASSERT_EQ(whole->size(), 1u);
  EXPECT_EQ(whole->front().bindings[0].value.text, rec->container_iri);
  auto joint = (*kb)->AskAll("object_joint(" + part + ", J, T), rdf_has(" + part +
                             ", knowrob:prismaticallyConnectedTo, C)");
  ASSERT_TRUE(joint.ok()) << joint.status();
  ASSERT_EQ(joint->size(), 1u);
  EXPECT_EQ(joint->front().ToText().find("prismatic") != std::string::npos, true)
      << joint->front().ToText();
  auto traj = (*kb)->AskAll("opening_trajectory(" + part + ", Ps), length(Ps, N)");
  ASSERT_TRUE(traj.ok()) << traj.status();
  ASSERT_EQ(traj->size(), 1u);
  EXPECT_EQ(traj->front().bindings[1].value.integer,
            static_cast<std::int64_t>(ep.result->trajectory.size()));

  // A cup at the drawer's centre, perceived after the episode, is in it.
  auto pose = (*kb)->AskAll("current_object_pose(" + part + ", P)");
  ASSERT_TRUE(pose.ok()) << pose.status();
  ASSERT_EQ(pose->size(), 1u);
  const auto& m = pose->front().bindings[0].value.args;
  ASSERT_EQ(m.size(), 16u);
  std::array<double, 16> cup{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  for (int k : {3, 7, 11}) cup[k] = m[k].kind == reason::Value::Kind::kFloat ? m[k].real : 0.0;
  const double later = ep.result->trajectory.back().timestamp + 10.0;
  const std::string cup_iri = "http://knowrob.org/kb/knowrob.owl#Cup67";
  ASSERT_TRUE((*kb)
                  ->Record([&](som::Writer& w) -> Status {
                    w.Individual(cup_iri, "http://knowrob.org/kb/knowrob.owl#Cup");
                    SOMKB_RETURN_IF_ERROR(w.Dimensions(cup_iri, 0.08, 0.08, 0.08));
                    return w.Perception(cup_iri, cup, later).status();
                  })
                  .ok());
  auto in =
      (*kb)->AskAll("holds(in_ContGeneric(knowrob:'Cup67', B), " + std::to_string(later) + ")");
  ASSERT_TRUE(in.ok()) << in.status();
  bool found = false;
  for (const auto& s : *in) found = found || s.bindings[0].value.text == rec->part_iri;
  EXPECT_TRUE(found) << in->size() << " containers";
}

TEST(EpisodeKbTest, SecondObservationConfirmsThePart) {
  const DrawerEpisode& ep = Episode();
  ASSERT_TRUE(ep.result.has_value()) << ep.error;
  auto kb = reason::KnowledgeBase::OpenMemory();
  ASSERT_TRUE(kb.ok()) << kb.status();
  auto first = RecordEpisode(**kb, *ep.result);
  ASSERT_TRUE(first.ok()) << first.status();
  EpisodeResult again = *ep.result;
  again.front.centre += 0.01 * again.front.width_axis;  // a slightly different measurement
  auto second = RecordEpisode(**kb, again);
  ASSERT_TRUE(second.ok()) << second.status();
  EXPECT_TRUE(second->reused);
  EXPECT_GT(second->reuse_iou, 0.3);
  EXPECT_EQ(second->part_iri, first->part_iri);
  EXPECT_EQ(second->container_iri, first->container_iri);
  auto drawers = (*kb)->AskAll("rdfs_individual_of(D, knowrob:'Drawer')");
  ASSERT_TRUE(drawers.ok()) << drawers.status();
  EXPECT_EQ(drawers->size(), 1u);
}

TEST(EpisodeKbTest, EpisodeWithoutTrajectoryIsRefused) {
  auto kb = reason::KnowledgeBase::OpenMemory();
  ASSERT_TRUE(kb.ok()) << kb.status();
  EpisodeResult empty;
  empty.dir = "nowhere";
  auto rec = RecordEpisode(**kb, empty);
  ASSERT_FALSE(rec.ok());
  EXPECT_EQ(rec.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(rec.status().message().find("nowhere"), std::string::npos);
}

}  // namespace
}  // namespace somkb::mapping
