// SPDX-License-Identifier: BSD-3-Clause
//
// Opening episodes recorded in the KB: the drawer, its cupboard, joint and
// trajectory as KnowRob's maps encode them; a cup perceived at the drawer's
// centre is in_ContGeneric of it; a second observation of the same part
// confirms it instead of minting a new one; an interpreted front is reused
// and its hypothesis joint replaced by the learnt one; two interpreted
// fronts that moved as one are merged, one that moved in part is split.
#include "somkb/mapping/episode_kb.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <random>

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

// A generated door episode: a front `width` wide and 0.7 m tall facing -y,
// centred at `centre`, hinged on its edge at +x (seen from the front, on the
// left), its handle turned 0..80 degrees with 3 mm noise; the joint learnt
// from that trajectory.
EpisodeResult DoorEpisode(const Eigen::Vector3d& centre, double width) {
  EpisodeResult r;
  r.dir = "generated_door";
  r.part_id = "GeneratedDoor";
  r.front.centre = centre;
  r.front.normal = -Eigen::Vector3d::UnitY();
  r.front.height_axis = Eigen::Vector3d::UnitZ();
  r.front.width_axis = r.front.normal.cross(r.front.height_axis);  // -x
  r.front.width_m = width;
  r.front.height_m = 0.7;
  r.front.complete = true;
  r.front.hinge_side = "left";
  const Eigen::Vector3d hinge = centre - 0.5 * width * r.front.width_axis;
  const Eigen::Vector3d handle =
      centre + (0.5 * width - 0.05) * r.front.width_axis + 0.03 * r.front.normal;
  std::mt19937 rng(11);
  std::normal_distribution<double> g(0.0, 0.003);
  for (int i = 0; i < 40; ++i) {
    const double a = (80.0 * i / 39.0) * 3.14159265358979 / 180.0;
    StampedPose p;
    p.timestamp = 100.0 + 0.1 * i;
    p.pose.linear() = Eigen::AngleAxisd(a, -Eigen::Vector3d::UnitZ()).toRotationMatrix();
    p.pose.translation() =
        hinge + p.pose.linear() * (handle - hinge) + Eigen::Vector3d(g(rng), g(rng), g(rng));
    r.trajectory.push_back(p);
  }
  auto joint = LearnArticulation(SamplesFromPoses(r.trajectory));
  if (joint.ok()) r.joint = *joint;
  return r;
}

// An interpretation's door front (x to the viewer's right, y up, z out) of
// `width` x 0.7 m at `centre` facing -y, hinged on `hinge`.
Front InterpretedDoor(const Eigen::Vector3d& centre, double width, HingeSide hinge) {
  Front front;
  Eigen::Matrix3d R;
  R.col(0) = Eigen::Vector3d::UnitX();
  R.col(1) = Eigen::Vector3d::UnitZ();
  R.col(2) = -Eigen::Vector3d::UnitY();
  front.T_world_front.linear() = R;
  front.T_world_front.translation() = centre;
  front.width = width;
  front.height = 0.7;
  front.klass = FrontClass::kDoor;
  front.hinge = hinge;
  front.confidence = 0.6;
  return front;
}

// A cupboard body behind fronts at y = 0.5 spanning x in [0.7, 1.3].
Cabinet CupboardBehind(std::vector<int> fronts) {
  Cabinet cabinet;
  cabinet.T_world_box.linear() =
      InterpretedDoor({0, 0, 0}, 1, HingeSide::kNone).T_world_front.linear();
  cabinet.T_world_box.translation() = Eigen::Vector3d(1.0, 0.79, 0.6);
  cabinet.size = Eigen::Vector3d(0.64, 0.9, 0.58);
  cabinet.fronts = std::move(fronts);
  return cabinet;
}

// The box of an object as the KB answers it: centre and (depth, width, height).
std::pair<Eigen::Vector3d, Eigen::Vector3d> BoxOf(const reason::KnowledgeBase& kb,
                                                  const std::string& iri) {
  auto s = kb.AskAll("object_extents(" + Quoted(iri) + ", D, W, H), current_object_pose(" +
                     Quoted(iri) + ", P)");
  EXPECT_TRUE(s.ok() && s->size() == 1u) << iri;
  if (!s.ok() || s->size() != 1u) return {};
  const auto& b = s->front().bindings;
  auto num = [](const reason::Value& v) {
    return v.kind == reason::Value::Kind::kFloat ? v.real : static_cast<double>(v.integer);
  };
  return {
      Eigen::Vector3d(num(b[3].value.args[3]), num(b[3].value.args[7]), num(b[3].value.args[11])),
      Eigen::Vector3d(num(b[0].value), num(b[1].value), num(b[2].value))};
}

// The interpretation saw two doors side by side (each with a hinge
// hypothesis, the right one with a handle); the episode opened one door over
// both: they are one. The larger becomes the part with the learnt joint, its
// size the measured one; the other is gone from the KB, its handle now the
// part's; the cupboard holds one door.
TEST(EpisodeKbTest, TwoFrontsThatMovedTogetherAreMergedIntoOne) {
  const Eigen::Vector3d centre(1.0, 0.5, 0.6);
  const EpisodeResult ep = DoorEpisode(centre, 0.6);
  ASSERT_EQ(ep.joint.type, JointModelType::kRevolute);
  SemanticMap map;
  // Seen from the front, x to the right: the left front is 0.32 wide, the right 0.27.
  map.fronts.push_back(
      InterpretedDoor(centre + Eigen::Vector3d(-0.14, 0, 0), 0.32, HingeSide::kLeft));
  map.fronts.push_back(
      InterpretedDoor(centre + Eigen::Vector3d(0.165, 0, 0), 0.27, HingeSide::kRight));
  Handle3d handle;
  handle.front = 1;
  handle.position = centre + Eigen::Vector3d(0.25, -0.03, 0);
  handle.size = Eigen::Vector3d(0.02, 0.12, 0.03);
  handle.confidence = 0.8;
  map.handles.push_back(handle);
  map.fronts[1].handles = {0};
  map.cabinets.push_back(CupboardBehind({0, 1}));
  auto kb = reason::KnowledgeBase::OpenMemory();
  ASSERT_TRUE(kb.ok()) << kb.status();
  auto interpreted = RecordSemanticMap(**kb, map, "http://knowrob.org/kb/knowrob.owl#Map1", 50.0);
  ASSERT_TRUE(interpreted.ok()) << interpreted.status();
  ASSERT_EQ(interpreted->fronts.size(), 2u);
  ASSERT_EQ(interpreted->joints.size(), 2u);
  const std::string kept = interpreted->fronts[0], gone = interpreted->fronts[1];

  auto rec = RecordEpisode(**kb, ep);
  ASSERT_TRUE(rec.ok()) << rec.status();
  EXPECT_TRUE(rec->reused);
  EXPECT_EQ(rec->part_iri, kept);
  ASSERT_EQ(rec->merged.size(), 1u);
  EXPECT_EQ(rec->merged[0], gone);
  EXPECT_TRUE(rec->split_from.empty());
  EXPECT_EQ(rec->container_iri, interpreted->cabinets[0]);
  EXPECT_EQ(Count(**kb, "rdf_has(" + Quoted(gone) + ", _, _)"), 0u) << "the absorbed front is gone";
  EXPECT_EQ(Count(**kb, "rdf_has(_, _, " + Quoted(gone) + ")"), 0u);
  for (const std::string& j : interpreted->joints)
    EXPECT_EQ(Count(**kb, "rdf_has(" + Quoted(j) + ", _, _)"), 0u) << "hypothesis " << j;
  auto joints = (*kb)->AskAll("object_joint(" + Quoted(kept) + ", J, T)");
  ASSERT_TRUE(joints.ok()) << joints.status();
  ASSERT_EQ(joints->size(), 1u);
  EXPECT_EQ(joints->front().bindings[0].value.text, rec->joint_iri);
  EXPECT_EQ(joints->front().bindings[1].value.text, "hinged");
  EXPECT_EQ(Count(**kb, "rdf_has(" + Quoted(kept) + ", knowrob:properPhysicalParts, " +
                            Quoted(interpreted->handles[0]) + ")"),
            1u);
  EXPECT_EQ(Count(**kb, "rdf_has(" + Quoted(interpreted->cabinets[0]) +
                            ", knowrob:properPhysicalParts, D), rdfs_individual_of(D, "
                            "knowrob:'Door')"),
            1u);
  const auto [at, size] = BoxOf(**kb, kept);
  EXPECT_NEAR(size.y(), 0.6, 1e-6);
  EXPECT_NEAR(at.x(), centre.x(), 0.01);
  EXPECT_EQ(Count(**kb, "rdf_has(" + Quoted(kept) + ", knowrob:widthOfObject, _)"), 1u);
}

// The interpretation saw one front 0.6 m wide where two doors of 0.3 m
// stand; the episode opened the left one only: the front was two. The moved
// half is a new door with the learnt joint in the same cupboard; the rest
// keeps its IRI and its hypothesis and is corrected to the other half.
TEST(EpisodeKbTest, OneFrontThatMovedInPartIsSplitInTwo) {
  const Eigen::Vector3d centre(1.0, 0.5, 0.6);
  // Seen from the front the left half is at larger x (width_axis is -x).
  const Eigen::Vector3d left = centre + Eigen::Vector3d(0.15, 0, 0);
  const EpisodeResult ep = DoorEpisode(left, 0.3);
  ASSERT_EQ(ep.joint.type, JointModelType::kRevolute);
  SemanticMap map;
  map.fronts.push_back(InterpretedDoor(centre, 0.6, HingeSide::kRight));
  map.cabinets.push_back(CupboardBehind({0}));
  auto kb = reason::KnowledgeBase::OpenMemory();
  ASSERT_TRUE(kb.ok()) << kb.status();
  auto interpreted = RecordSemanticMap(**kb, map, "http://knowrob.org/kb/knowrob.owl#Map1", 50.0);
  ASSERT_TRUE(interpreted.ok()) << interpreted.status();
  const std::string whole = interpreted->fronts[0];

  auto rec = RecordEpisode(**kb, ep);
  ASSERT_TRUE(rec.ok()) << rec.status();
  EXPECT_FALSE(rec->reused);
  EXPECT_EQ(rec->split_from, whole);
  EXPECT_NE(rec->part_iri, whole);
  EXPECT_TRUE(rec->merged.empty());
  EXPECT_EQ(rec->container_iri, interpreted->cabinets[0]);
  EXPECT_EQ(Count(**kb, "rdf_has(" + Quoted(interpreted->cabinets[0]) +
                            ", knowrob:properPhysicalParts, D), rdfs_individual_of(D, "
                            "knowrob:'Door')"),
            2u);
  auto joints = (*kb)->AskAll("object_joint(" + Quoted(rec->part_iri) + ", J, T)");
  ASSERT_TRUE(joints.ok()) << joints.status();
  ASSERT_EQ(joints->size(), 1u);
  EXPECT_EQ(joints->front().bindings[1].value.text, "hinged");
  EXPECT_EQ(Count(**kb, "object_joint(" + Quoted(whole) + ", _, hinged)"), 1u)
      << "the rest keeps its own hypothesis";
  const auto [rest_at, rest_size] = BoxOf(**kb, whole);
  EXPECT_NEAR(rest_size.y(), 0.3, 1e-6) << "the rest's width is corrected";
  EXPECT_NEAR(rest_size.z(), 0.7, 1e-6);
  EXPECT_NEAR(rest_at.x(), centre.x() - 0.15, 1e-6) << "the rest is the right half";
  EXPECT_EQ(Count(**kb, "rdf_has(" + Quoted(whole) + ", knowrob:widthOfObject, _)"), 1u);
  const auto [part_at, part_size] = BoxOf(**kb, rec->part_iri);
  EXPECT_NEAR(part_size.y(), 0.3, 1e-6);
  EXPECT_NEAR(part_at.x(), left.x(), 1e-6);
}

// A front measured a little narrower than the map's (a door found 5 cm
// short) is the same front, not a split.
TEST(EpisodeKbTest, AFrontMeasuredSlightlySmallIsConfirmedNotSplit) {
  const Eigen::Vector3d centre(1.0, 0.5, 0.6);
  const EpisodeResult ep = DoorEpisode(centre + Eigen::Vector3d(0.025, 0, 0), 0.55);
  SemanticMap map;
  map.fronts.push_back(InterpretedDoor(centre, 0.6, HingeSide::kRight));
  map.cabinets.push_back(CupboardBehind({0}));
  auto kb = reason::KnowledgeBase::OpenMemory();
  ASSERT_TRUE(kb.ok()) << kb.status();
  auto interpreted = RecordSemanticMap(**kb, map, "http://knowrob.org/kb/knowrob.owl#Map1", 50.0);
  ASSERT_TRUE(interpreted.ok()) << interpreted.status();
  auto rec = RecordEpisode(**kb, ep);
  ASSERT_TRUE(rec.ok()) << rec.status();
  EXPECT_TRUE(rec->reused);
  EXPECT_EQ(rec->part_iri, interpreted->fronts[0]);
  EXPECT_TRUE(rec->split_from.empty());
  EXPECT_TRUE(rec->merged.empty());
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
