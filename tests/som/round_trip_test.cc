// SPDX-License-Identifier: BSD-3-Clause
//
// What som::Writer writes is what reason reads: objects, perceptions at
// several times (in and across batches, out of order), dimensions, parts, a
// joint and an opening trajectory, written into a KnowledgeBase and read back
// through the rule engine's predicates.
#include <gtest/gtest.h>

#include <algorithm>

#include "somkb/reason/knowledge_base.h"
#include "somkb/som/vocabulary.h"
#include "somkb/som/writer.h"

namespace somkb::som {
namespace {

using reason::KnowledgeBase;
using vocab::Knowrob;

const std::string kMap = Knowrob("SemanticEnvironmentMap_Test");
const std::string kCupboard = Knowrob("Cupboard1");
const std::string kDoor = Knowrob("Door1");
const std::string kCup = Knowrob("Cup1");

Eigen::Isometry3d At(double x, double y, double z) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(x, y, z);
  return T;
}

// The values of `var` over all solutions of `goal`, as text, sorted.
std::vector<std::string> Values(const KnowledgeBase& kb,
                                const std::string& goal,
                                const std::string& var) {
  auto sols = kb.AskAll(goal);
  EXPECT_TRUE(sols.ok()) << goal << ": " << sols.status();
  std::vector<std::string> out;
  if (!sols.ok()) return out;
  for (const auto& s : *sols) {
    for (const auto& b : s.bindings) {
      if (b.name == var) {
        out.push_back(b.value.kind == reason::Value::Kind::kAtom ? b.value.text : b.value.ToText());
      }
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

bool True(const KnowledgeBase& kb, const std::string& goal) {
  reason::AskOptions o;
  o.limit = 1;
  auto sols = kb.AskAll(goal, o);
  EXPECT_TRUE(sols.ok()) << goal << ": " << sols.status();
  return sols.ok() && !sols->empty();
}

std::string Q(const std::string& iri) { return "'" + iri + "'"; }

class RoundTripTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto kb = KnowledgeBase::OpenMemory();
    ASSERT_TRUE(kb.ok()) << kb.status();
    kb_ = std::move(kb).value();
    // Batch 1: the map, the furniture, the cup outside and then inside.
    Status st = kb_->Record([&](Writer& w) -> Status {
      w.Map(kMap, "test kitchen");
      w.Individual(kCupboard, Knowrob("Cupboard"), "cupboard");
      w.Individual(kDoor, Knowrob("Door"), "door");
      w.Individual(kCup, Knowrob("Cup"), "cup");
      for (const std::string& o : {kCupboard, kDoor, kCup}) w.InMap(o, kMap);
      w.Part(kCupboard, kDoor);
      SOMKB_RETURN_IF_ERROR(w.Dimensions(kCupboard, 0.6, 0.8, 0.7));
      SOMKB_RETURN_IF_ERROR(w.Dimensions(kDoor, 0.02, 0.8, 0.7));
      SOMKB_RETURN_IF_ERROR(w.Dimensions(kCup, Eigen::Vector3d(0.08, 0.08, 0.1)));
      SOMKB_RETURN_IF_ERROR(w.Perception(kCupboard, At(1, 0, 0.35), 100).status());
      SOMKB_RETURN_IF_ERROR(w.Perception(kDoor, At(1.45, 0, 0.35), 100).status());
      // Written out of time order on purpose.
      SOMKB_ASSIGN_OR_RETURN(p200_, w.Perception(kCup, At(1, 0, 0.3), 200));
      SOMKB_ASSIGN_OR_RETURN(p100_, w.Perception(kCup, At(5, 5, 0.05), 100));
      JointSpec j;
      j.kind = JointSpec::Kind::kHinged;
      j.parent = kCupboard;
      j.child = kDoor;
      j.axis = Eigen::Vector3d(0, 0, 1);
      j.origin = Eigen::Vector3d(1.45, -0.4, 0.35);
      j.lower = 0;
      j.upper = 1.57;
      j.turn_radius_m = 0.75;
      SOMKB_ASSIGN_OR_RETURN(joint_, w.Joint(j));
      std::vector<TrajectoryPoint> pts;
      // Inside the cupboard's box: they must still not count as contained objects.
      for (int i = 0; i < 3; ++i) pts.push_back({At(1.0 + 0.1 * i, 0.3, 0.5), 400.0 + i});
      SOMKB_ASSIGN_OR_RETURN(traj_, w.OpeningTrajectory(kDoor, pts));
      SOMKB_RETURN_IF_ERROR(w.Confidence(kDoor, 0.9));
      return Status::Ok();
    });
    ASSERT_TRUE(st.ok()) << st;
    // Batch 2: the cup leaves the cupboard; chained to batch 1's perceptions.
    st = kb_->Record([&](Writer& w) -> Status {
      SOMKB_ASSIGN_OR_RETURN(p300_, w.Perception(kCup, At(5, 5, 0.05), 300));
      return Status::Ok();
    });
    ASSERT_TRUE(st.ok()) << st;
  }

  std::unique_ptr<KnowledgeBase> kb_;
  std::string p100_, p200_, p300_, joint_, traj_;
};

TEST_F(RoundTripTest, PosesAndDetectionsAtPastTimes) {
  EXPECT_EQ(Values(*kb_, "object_detection(" + Q(kCup) + ", 250, D)", "D"),
            std::vector<std::string>{p200_});
  EXPECT_EQ(Values(*kb_, "object_detection(" + Q(kCup) + ", 150, D)", "D"),
            std::vector<std::string>{p100_});
  EXPECT_EQ(Values(*kb_, "object_pose_at_time(" + Q(kCup) + ", 250, P), nth0(3, P, X)", "X"),
            std::vector<std::string>{"1.0"});
  EXPECT_EQ(Values(*kb_, "object_pose_at_time(" + Q(kCup) + ", 350, P), nth0(3, P, X)", "X"),
            std::vector<std::string>{"5.0"});
  EXPECT_EQ(Values(*kb_, "latest_detection_of_instance(" + Q(kCup) + ", D)", "D"),
            std::vector<std::string>{p300_});
}

TEST_F(RoundTripTest, DetectionChainIsStatedInTimeOrder) {
  const std::string prev = Q(std::string(vocab::kPreviousDetectionOfObject));
  EXPECT_EQ(Values(*kb_, "rdf_has(" + Q(p300_) + ", " + prev + ", P)", "P"),
            std::vector<std::string>{p200_});
  EXPECT_EQ(Values(*kb_, "rdf_has(" + Q(p200_) + ", " + prev + ", P)", "P"),
            std::vector<std::string>{p100_});
  EXPECT_TRUE(Values(*kb_, "rdf_has(" + Q(p100_) + ", " + prev + ", P)", "P").empty());
  EXPECT_EQ(
      Values(*kb_,
             "rdf_has(" + Q(kCup) + ", " + Q(std::string(vocab::kLatestDetectionOfObject)) + ", L)",
             "L"),
      std::vector<std::string>{p300_});
}

TEST_F(RoundTripTest, DimensionsPartsAndMap) {
  EXPECT_EQ(Values(*kb_, "object_extents(" + Q(kCupboard) + ", D, W, H)", "D"),
            std::vector<std::string>{"0.6"});
  EXPECT_EQ(Values(*kb_, "object_extents(" + Q(kCupboard) + ", D, W, H)", "W"),
            std::vector<std::string>{"0.8"});
  EXPECT_EQ(Values(*kb_, "map_object_dimensions(" + Q(kCup) + ", W, D, H)", "H"),
            std::vector<std::string>{"0.1"});
  // The door and the joint (a part of the door, as object_joint/3 reads it).
  EXPECT_EQ(Values(*kb_, "map_child_objects(" + Q(kCupboard) + ", C)", "C"),
            std::vector<std::string>{"['" + kDoor + "']"});
  const std::vector<std::string> roots{kCup, kCupboard};
  EXPECT_EQ(Values(*kb_, "map_root_objects(" + Q(kMap) + ", Os), member(O, Os)", "O"), roots);
  EXPECT_EQ(Values(*kb_, "map_object_label(" + Q(kCup) + ", L)", "L"),
            std::vector<std::string>{"cup"});
}

TEST_F(RoundTripTest, ContainmentAtPastTimes) {
  EXPECT_FALSE(True(*kb_, "holds(in_ContGeneric(" + Q(kCup) + ", " + Q(kCupboard) + "), 150)"));
  EXPECT_TRUE(True(*kb_, "holds(in_ContGeneric(" + Q(kCup) + ", " + Q(kCupboard) + "), 250)"));
  EXPECT_FALSE(True(*kb_, "holds(in_ContGeneric(" + Q(kCup) + ", " + Q(kCupboard) + "), 350)"));
  // Trajectory points have poses but are no objects of the spatial relations.
  EXPECT_EQ(Values(*kb_, "holds(in_ContGeneric(X, " + Q(kCupboard) + "), 450)", "X"),
            std::vector<std::string>{});
  EXPECT_EQ(Values(*kb_, "holds(in_ContGeneric(X, " + Q(kCupboard) + "), 250)", "X"),
            std::vector<std::string>{kCup});
}

TEST_F(RoundTripTest, JointAndTrajectory) {
  EXPECT_EQ(Values(*kb_, "object_joint(" + Q(kDoor) + ", J, T)", "J"),
            std::vector<std::string>{joint_});
  EXPECT_EQ(Values(*kb_, "object_joint(" + Q(kDoor) + ", J, T)", "T"),
            std::vector<std::string>{"hinged"});
  EXPECT_EQ(Values(*kb_, "joint_limits(" + Q(joint_) + ", Lo, Hi)", "Hi"),
            std::vector<std::string>{"1.57"});
  EXPECT_TRUE(True(*kb_, "rdf_has(" + Q(kDoor) + ", knowrob:hingedTo, " + Q(kCupboard) + ")"));
  // The paper's query shape on the trajectory.
  auto pts = Values(*kb_,
                    "rdf_has(" + Q(kDoor) +
                        ", knowrob:openingTrajectory, Traj), findall(P, rdf_has(Traj, "
                        "knowrob:pointOnTrajectory, P), Ps), length(Ps, N)",
                    "N");
  EXPECT_EQ(pts, std::vector<std::string>{"3"});
  EXPECT_EQ(Values(*kb_, "opening_trajectory(" + Q(kDoor) + ", [[X|_]|_])", "X"),
            std::vector<std::string>{"1.0"});
  // Each point is positioned by a TouchPerception with a pose and a time.
  auto touch = Values(*kb_,
                      "rdf_has(" + Q(traj_) +
                          ", knowrob:firstPointOnTrajectory, P), rdf_has(D, knowrob:objectActedOn, "
                          "P), rdf_has(D, rdf:type, knowrob:'TouchPerception'), "
                          "object_pose_at_time(P, 400, Pose), nth0(7, Pose, Y)",
                      "Y");
  EXPECT_EQ(touch, std::vector<std::string>{"0.3"});
  EXPECT_EQ(
      Values(*kb_,
             "rdf_has_value(" + Q(kDoor) + ", " + Q(std::string(vocab::kSomkbConfidence)) + ", C)",
             "C"),
      std::vector<std::string>{"0.9"});
}

TEST_F(RoundTripTest, PerceiveChainsAfterWriterBatches) {
  // perceive/3 goes through the same writer: it chains to batch 2's perception.
  auto sols = kb_->AskAll("perceive(" + Q(kCup) + ", [1,0,0,1, 0,1,0,0, 0,0,1,0.3, 0,0,0,1], 500)");
  ASSERT_TRUE(sols.ok()) << sols.status();
  ASSERT_EQ(sols->size(), 1u);
  auto latest = Values(*kb_, "latest_detection_of_instance(" + Q(kCup) + ", D)", "D");
  ASSERT_EQ(latest.size(), 1u);
  EXPECT_EQ(
      Values(*kb_, "rdf_has(" + Q(latest[0]) + ", knowrob:previousDetectionOfObject, P)", "P"),
      std::vector<std::string>{p300_});
  EXPECT_TRUE(True(*kb_, "holds(in_ContGeneric(" + Q(kCup) + ", " + Q(kCupboard) + "), 600)"));
}

}  // namespace
}  // namespace somkb::som
