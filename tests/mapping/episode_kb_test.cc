// SPDX-License-Identifier: BSD-3-Clause
//
// Opening episodes recorded in the KB: the drawer, its cupboard, joint and
// trajectory as KnowRob's maps encode them; a cup perceived at the drawer's
// centre is in_ContGeneric of it; a second observation of the same part
// confirms it instead of minting a new one; an interpreted front is reused
// and its hypothesis joint replaced by the learnt one.
#include "somkb/mapping/episode_kb.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "mapping/test_util.h"
#include "somkb/mapping/articulation_kb.h"
#include "somkb/mapping/interpret.h"
#include "somkb/mapping/interpret_kb.h"
#include "somkb/reason/knowledge_base.h"
#include "somkb/sim/simulator.h"
#include "somkb/som/writer.h"

namespace somkb::mapping {
namespace {
namespace fs = std::filesystem;
using test_support::TempDir;

std::string Quoted(const std::string& iri) { return "'" + iri + "'"; }

std::size_t Count(const reason::KnowledgeBase& kb, const std::string& goal) {
  auto s = kb.AskAll(goal);
  EXPECT_TRUE(s.ok()) << goal << ": " << s.status();
  return s.ok() ? s->size() : 0;
}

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

// An interpretation's front where the episode's drawer is, 1 cm off and
// taken for a left-hinged door (so its box is a thin board and its joint a
// hinge hypothesis), in a drawer cabinet: the episode reuses the front and
// the cabinet, corrects the class, and its learnt prismatic joint replaces
// the hypothesis: the part has one joint, one size and one trajectory.
TEST(EpisodeKbTest, InterpretedFrontGetsTheLearntJointInsteadOfItsHypothesis) {
  const DrawerEpisode& ep = Episode();
  ASSERT_TRUE(ep.result.has_value()) << ep.error;
  const MeasuredFront& f = ep.result->front;
  SemanticMap map;
  Front front;
  // The interpretation's front axes: x to the viewer's right, y up, z out.
  Eigen::Matrix3d R;
  R.col(0) = -f.width_axis;
  R.col(1) = f.height_axis;
  R.col(2) = f.normal;
  front.T_world_front.linear() = R;
  front.T_world_front.translation() = f.centre + 0.01 * f.width_axis;
  front.width = f.width_m - 0.02;
  front.height = f.height_m;
  front.klass = FrontClass::kDoor;
  front.hinge = HingeSide::kLeft;
  front.confidence = 0.6;
  map.fronts.push_back(front);
  Cabinet cabinet;
  cabinet.T_world_box.linear() = R;
  cabinet.T_world_box.translation() = f.centre - 0.29 * f.normal;
  cabinet.size = Eigen::Vector3d(f.width_m + 0.04, f.height_m + 0.3, 0.58);
  cabinet.fronts = {0};
  map.cabinets.push_back(cabinet);
  auto kb = reason::KnowledgeBase::OpenMemory();
  ASSERT_TRUE(kb.ok()) << kb.status();
  auto interpreted = RecordSemanticMap(**kb, map, "http://knowrob.org/kb/knowrob.owl#Map1", 50.0);
  ASSERT_TRUE(interpreted.ok()) << interpreted.status();
  ASSERT_EQ(interpreted->joints.size(), 1u);
  const std::string part = Quoted(interpreted->fronts[0]);
  ASSERT_EQ(Count(**kb, "object_joint(" + part + ", _, hinged)"), 1u);

  auto rec = RecordEpisode(**kb, *ep.result);
  ASSERT_TRUE(rec.ok()) << rec.status();
  EXPECT_TRUE(rec->reused);
  EXPECT_EQ(rec->part_iri, interpreted->fronts[0]);
  EXPECT_EQ(rec->container_iri, interpreted->cabinets[0]);
  EXPECT_EQ(rec->replaced_joints, 1);
  auto joints = (*kb)->AskAll("object_joint(" + part + ", J, T)");
  ASSERT_TRUE(joints.ok()) << joints.status();
  ASSERT_EQ(joints->size(), 1u);
  EXPECT_EQ(joints->front().bindings[0].value.text, rec->joint_iri);
  EXPECT_EQ(joints->front().bindings[1].value.text, "prismatic");
  EXPECT_EQ(Count(**kb, "rdf_has(" + Quoted(interpreted->joints[0]) + ", _, _)"), 0u)
      << "the hypothesis is gone";
  EXPECT_EQ(Count(**kb, "rdf_has(" + part + ", knowrob:hingedTo, _)"), 0u);
  EXPECT_EQ(Count(**kb, "rdf_has(" + part + ", knowrob:prismaticallyConnectedTo, " +
                            Quoted(rec->container_iri) + ")"),
            1u);
  EXPECT_EQ(Count(**kb, "rdfs_individual_of(" + part + ", knowrob:'Drawer')"), 1u);
  EXPECT_EQ(Count(**kb, "rdf_has(" + part + ", rdf:type, knowrob:'Door')"), 0u);
  EXPECT_EQ(Count(**kb, "rdf_has(" + part + ", knowrob:widthOfObject, _)"), 1u);
  EXPECT_EQ(Count(**kb, "rdf_has(" + part + ", knowrob:openingTrajectory, _)"), 1u);

  // A second opening of the same part replaces the first's joint again.
  auto again = RecordEpisode(**kb, *ep.result);
  ASSERT_TRUE(again.ok()) << again.status();
  EXPECT_EQ(again->replaced_joints, 1);
  EXPECT_EQ(Count(**kb, "object_joint(" + part + ", _, _)"), 1u);
  EXPECT_EQ(Count(**kb, "rdf_has(" + part + ", knowrob:openingTrajectory, _)"), 1u);
}

// Where the map has no container, the episode's cupboard gets a box behind
// the front, so that what lies in the drawer is in the cupboard too.
TEST(EpisodeKbTest, MintedCupboardHasABoxBehindTheFront) {
  const DrawerEpisode& ep = Episode();
  ASSERT_TRUE(ep.result.has_value()) << ep.error;
  auto kb = reason::KnowledgeBase::OpenMemory();
  ASSERT_TRUE(kb.ok()) << kb.status();
  auto rec = RecordEpisode(**kb, *ep.result);
  ASSERT_TRUE(rec.ok()) << rec.status();
  auto dims =
      (*kb)->AskAll("object_extents(" + Quoted(rec->container_iri) +
                    ", D, W, H), current_object_pose(" + Quoted(rec->container_iri) + ", P)");
  ASSERT_TRUE(dims.ok()) << dims.status();
  ASSERT_EQ(dims->size(), 1u);
  const auto& b = dims->front().bindings;
  EXPECT_GE(b[0].value.real, 0.55 - 1e-9);
  EXPECT_NEAR(b[1].value.real, ep.result->front.width_m, 1e-9);
  EXPECT_NEAR(b[2].value.real, ep.result->front.height_m, 1e-9);
  ASSERT_EQ(b[3].value.args.size(), 16u);
  const Eigen::Vector3d centre(b[3].value.args[3].real, b[3].value.args[7].real,
                               b[3].value.args[11].real);
  // Its centre is half its depth behind the front, straight back.
  EXPECT_NEAR((ep.result->front.centre - centre).dot(ep.result->front.normal),
              0.5 * b[0].value.real, 1e-6);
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

namespace somkb::mapping {
namespace {

class ArticulationKbTest : public ::testing::Test {
 protected:
  void SetUp() override { ASSERT_TRUE(RegisterArticulationExtension().ok()); }
};

TEST_F(ArticulationKbTest, ModelOfARecordedEpisode) {
  const DrawerEpisode& ep = Episode();
  ASSERT_TRUE(ep.result.has_value()) << ep.error;
  auto kb = reason::KnowledgeBase::OpenMemory();
  ASSERT_TRUE(kb.ok()) << kb.status();
  auto rec = RecordEpisode(**kb, *ep.result);
  ASSERT_TRUE(rec.ok()) << rec.status();
  const std::string part = Quoted(rec->part_iri);
  auto model =
      (*kb)->AskAll("articulation_model(" + part + ", prismatic([X, Y, Z], L, U)), opening_pose(" +
                    part + ", 0.1, Pose)");
  ASSERT_TRUE(model.ok()) << model.status();
  ASSERT_EQ(model->size(), 1u);
  const auto& b = model->front().bindings;
  const Eigen::Vector3d axis(b[0].value.real, b[1].value.real, b[2].value.real);
  EXPECT_GT(axis.dot(ep.result->joint.axis), std::cos(2.0 * 3.14159265 / 180.0));
  EXPECT_NEAR(b[4].value.real, ep.result->joint.upper, 0.01);
  ASSERT_EQ(b[5].value.args.size(), 16u);
  const Eigen::Vector3d at(b[5].value.args[3].real, b[5].value.args[7].real,
                           b[5].value.args[11].real);
  EXPECT_LT((at - ep.result->joint.PositionAt(0.1)).norm(), 0.01);
}

TEST_F(ArticulationKbTest, ModelOfPlainTouchPerceptions) {
  auto kb = reason::KnowledgeBase::OpenMemory();
  ASSERT_TRUE(kb.ok()) << kb.status();
  const std::string door = "http://knowrob.org/kb/knowrob.owl#Door7";
  const std::string kr = "http://knowrob.org/kb/knowrob.owl#";
  // A handle 0.4 m from a vertical hinge at (1, 2, 0.5), turning 0..80 degrees.
  const Eigen::Vector3d hinge(1.0, 2.0, 0.5);
  std::vector<TrajectorySample> direct;
  ASSERT_TRUE(
      (*kb)
          ->Record([&](som::Writer& w) -> Status {
            w.Individual(door, kr + "Door");
            w.Individual(kr + "Traj7", kr + "Trajectory");
            w.Relation(door, kr + "openingTrajectory", kr + "Traj7");
            for (int i = 0; i < 20; ++i) {
              const double a = (80.0 * i / 19.0) * 3.14159265 / 180.0;
              Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
              T.linear() = Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).matrix();
              T.translation() = hinge + T.linear() * Eigen::Vector3d(0.4, 0, 0);
              direct.push_back({100.0 + i, T.translation(), Eigen::Quaterniond(T.linear())});
              const std::string p = kr + "Traj7_P" + std::to_string(i);
              w.Individual(p, kr + "Point3D");
              w.Relation(kr + "Traj7", kr + "pointOnTrajectory", p);
              som::PerceptionOptions po;
              po.perception_class = kr + "TouchPerception";
              SOMKB_RETURN_IF_ERROR(w.Perception(p, T, 100.0 + i, po).status());
            }
            return Status::Ok();
          })
          .ok());
  auto model =
      (*kb)->AskAll("articulation_model(knowrob:'Door7', revolute(A, [OX, OY, OZ], L, U))");
  ASSERT_TRUE(model.ok()) << model.status();
  ASSERT_EQ(model->size(), 1u);
  const auto& b = model->front().bindings;
  ASSERT_EQ(b[0].value.args.size(), 3u);
  EXPECT_GT(std::fabs(b[0].value.args[2].real), 0.999);
  EXPECT_NEAR(b[1].value.real, hinge.x(), 0.01);
  EXPECT_NEAR(b[2].value.real, hinge.y(), 0.01);
  // The KB's model is the learner's on the same poses (which leaves one end sample of
  // the 20 noise-free ones out of its range here: 76 of 80 degrees).
  auto learnt = LearnArticulation(direct);
  ASSERT_TRUE(learnt.ok()) << learnt.status();
  EXPECT_NEAR(b[4].value.real, learnt->lower, 1e-6);
  EXPECT_NEAR(b[5].value.real, learnt->upper, 1e-6);
  EXPECT_GT(b[5].value.real - b[4].value.real, 70.0 * 3.14159265 / 180.0);
  auto n = (*kb)->AskAll("somkb_trajectory_samples(knowrob:'Door7', S), length(S, N)");
  ASSERT_TRUE(n.ok()) << n.status();
  ASSERT_EQ(n->size(), 1u);
  EXPECT_EQ(n->front().bindings[1].value.integer, 20);
  auto none = (*kb)->AskAll("articulation_model(knowrob:'Nothing', M)");
  ASSERT_TRUE(none.ok()) << none.status();
  EXPECT_TRUE(none->empty());
}

}  // namespace
}  // namespace somkb::mapping
