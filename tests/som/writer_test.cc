// SPDX-License-Identifier: BSD-3-Clause
//
// som::Writer on its own: fresh IRIs, the encoding of a perception, the
// detection chain over a KB's perceptions and a batch's, argument checks.
#include "somkb/som/writer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <set>

#include "somkb/som/vocabulary.h"

namespace somkb::som {
namespace {

using vocab::Knowrob;

// A KB view with a few perceptions of one object, for chaining.
class FakeView final : public KbView {
 public:
  std::set<std::string> iris;
  std::map<std::string, std::vector<PerceptionRef>> perceptions;
  std::map<std::string, std::vector<std::string>> latest;
  bool Exists(std::string_view iri) const override { return iris.count(std::string(iri)) != 0; }
  std::vector<PerceptionRef> PerceptionsOf(std::string_view object) const override {
    auto it = perceptions.find(std::string(object));
    return it == perceptions.end() ? std::vector<PerceptionRef>{} : it->second;
  }
  std::vector<std::string> LatestDetections(std::string_view object) const override {
    auto it = latest.find(std::string(object));
    return it == latest.end() ? std::vector<std::string>{} : it->second;
  }
};

// Objects (as text) of statements s p ? in `list`.
std::vector<std::string> Objects(const std::vector<Statement>& list,
                                 const std::string& s,
                                 std::string_view p) {
  std::vector<std::string> out;
  for (const Statement& st : list) {
    if (st.s.value == s && st.p.value == p) out.push_back(st.o.value);
  }
  std::sort(out.begin(), out.end());
  return out;
}

TEST(WriterTest, FreshIrisAvoidTheKbAndEachOther) {
  FakeView view;
  view.iris = {Knowrob("Cup"), Knowrob("Cup_2")};
  Writer w(view);
  EXPECT_EQ(w.FreshIri(vocab::kKnowrob, "Cup"), Knowrob("Cup_3"));
  EXPECT_EQ(w.FreshIri(vocab::kKnowrob, "Cup"), Knowrob("Cup_4"));
  EXPECT_EQ(w.FreshIri(vocab::kKnowrob, "a b/c"), Knowrob("a_b_c"));
}

TEST(WriterTest, PerceptionIsKnowRobsEncoding) {
  EmptyKbView view;
  Writer w(view);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(1, 2, 3);
  auto d = w.Perception(Knowrob("Cup67"), T, 1377777000.5);
  ASSERT_TRUE(d.ok()) << d.status();
  EXPECT_EQ(*d, Knowrob("SemanticMapPerception_Cup67_1377777000.5"));
  Changes c = w.Take();
  EXPECT_TRUE(c.remove.empty());
  EXPECT_EQ(Objects(c.add, *d, vocab::kRdfType),
            std::vector<std::string>{std::string(vocab::kSemanticMapPerception)});
  EXPECT_EQ(Objects(c.add, *d, vocab::kStartTime),
            std::vector<std::string>{Knowrob("timepoint_1377777000.5")});
  const auto m = Objects(c.add, *d, vocab::kEventOccursAt);
  ASSERT_EQ(m.size(), 1u);
  EXPECT_EQ(m[0], Knowrob("RotationMatrix3D_Cup67_1377777000.5"));
  EXPECT_EQ(Objects(c.add, m[0], vocab::kMatrixElements[3]), std::vector<std::string>{"1.0"});
  EXPECT_EQ(Objects(c.add, m[0], vocab::kMatrixElements[11]), std::vector<std::string>{"3.0"});
  EXPECT_EQ(Objects(c.add, Knowrob("Cup67"), vocab::kLatestDetectionOfObject),
            std::vector<std::string>{*d});
  for (const Statement& st : c.add) EXPECT_EQ(st.graph, Graph::kSpatial) << st.p.value;
}

TEST(WriterTest, ChainsABatchAndTheKbInTimeOrder) {
  const std::string cup = Knowrob("Cup");
  FakeView view;
  const std::string p100 = Knowrob("P100"), p300 = Knowrob("P300");
  view.iris = {cup, p100, p300};
  view.perceptions[cup] = {{p100, 100, std::nullopt}, {p300, 300, p100}};
  view.latest[cup] = {p300};
  Writer w(view);
  const std::array<double, 16> id = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  auto p400 = w.Perception(cup, id, 400);
  auto p200 = w.Perception(cup, id, 200);  // between the KB's two
  auto p50 = w.Perception(cup, id, 50);    // before every one
  ASSERT_TRUE(p400.ok() && p200.ok() && p50.ok());
  Changes c = w.Take();
  const std::string prev(vocab::kPreviousDetectionOfObject);
  EXPECT_EQ(Objects(c.add, p100, prev), std::vector<std::string>{*p50});
  EXPECT_EQ(Objects(c.add, *p200, prev), std::vector<std::string>{p100});
  EXPECT_EQ(Objects(c.add, p300, prev), std::vector<std::string>{*p200});
  EXPECT_EQ(Objects(c.add, *p400, prev), std::vector<std::string>{p300});
  EXPECT_TRUE(Objects(c.add, *p50, prev).empty());
  // p300's old link to p100 goes, the latest moves from p300 to p400.
  EXPECT_EQ(Objects(c.remove, p300, prev), std::vector<std::string>{p100});
  EXPECT_EQ(Objects(c.remove, cup, vocab::kLatestDetectionOfObject),
            std::vector<std::string>{p300});
  EXPECT_EQ(Objects(c.add, cup, vocab::kLatestDetectionOfObject), std::vector<std::string>{*p400});
}

TEST(WriterTest, RefusesBadInputNamingIt) {
  EmptyKbView view;
  Writer w(view);
  std::array<double, 16> bad{};
  bad[3] = std::nan("");
  auto p = w.Perception(Knowrob("Cup"), bad, 1);
  ASSERT_FALSE(p.ok());
  EXPECT_NE(p.status().message().find("non-finite"), std::string::npos);
  EXPECT_FALSE(w.Dimensions(Knowrob("Cup"), -1, 1, 1).ok());
  JointSpec j;
  j.parent = Knowrob("Cupboard");
  j.child = Knowrob("Door");
  j.axis = Eigen::Vector3d::Zero();
  auto jr = w.Joint(j);
  ASSERT_FALSE(jr.ok());
  EXPECT_NE(jr.status().message().find("axis"), std::string::npos);
  EXPECT_FALSE(w.OpeningTrajectory(Knowrob("Door"), {}).ok());
  EXPECT_FALSE(w.Confidence(Knowrob("Door"), 1.5).ok());
}

TEST(VocabularyTest, TimePointsRoundTrip) {
  EXPECT_EQ(vocab::TimePointIri(1700000000), Knowrob("timepoint_1700000000"));
  EXPECT_EQ(vocab::FormatSeconds(0.1), "0.1");
  EXPECT_EQ(vocab::SecondsOfTimePoint(vocab::TimePointIri(1377777000.25)), 1377777000.25);
  EXPECT_FALSE(vocab::SecondsOfTimePoint(Knowrob("Cup")).has_value());
  EXPECT_EQ(vocab::LocalName(Knowrob("Cup67")), "Cup67");
}

}  // namespace
}  // namespace somkb::som
