// SPDX-License-Identifier: BSD-3-Clause
//
// Registration: known rigid transforms recovered on real views, the pose
// graph, ATE, feature guesses, and the whole import on tum_fr1_desk.
#include "somkb/mapping/registration.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "somkb/mapping/import.h"
#include "somkb/mapping/import_kb.h"
#include "somkb/mapping/preprocess.h"
#include "somkb/reason/knowledge_base.h"
#include "somkb/store/snapshot.h"
#include "somkb/store/triple_store.h"

namespace somkb::mapping {
namespace {
namespace fs = std::filesystem;

const std::string kData = std::string(SOMKB_SHARED_DIR) + "/data";

#define REQUIRE_SHARED(path) \
  if (!fs::exists(path)) GTEST_SKIP() << "needs " << (path) << " (../shared/data absent)"

double TranslationErrorMm(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return (a.inverse() * b).translation().norm() * 1000.0;
}
double RotationErrorDeg(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd((a.inverse() * b).linear()).angle() * 180.0 / M_PI;
}

PointSet Transformed(const PointSet& in, const Eigen::Isometry3d& t) {
  PointSet out = in;
  const Eigen::Matrix3f r = t.linear().cast<float>();
  const Eigen::Vector3f d = t.translation().cast<float>();
  for (auto& p : out.points) p = r * p + d;
  for (auto& n : out.normals) n = r * n;
  return out;
}

Eigen::Isometry3d Motion(double tx, double ty, double tz, double deg, const Eigen::Vector3d& axis) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::AngleAxisd(deg * M_PI / 180.0, axis.normalized()).toRotationMatrix();
  t.translation() = Eigen::Vector3d(tx, ty, tz);
  return t;
}

TEST(RegistrationTest, RecoversKnownTransformOnBunny) {
  REQUIRE_SHARED(kData + "/pcl/bun0.pcd");
  auto view = LoadPcdView(kData + "/pcl/bun0.pcd");
  ASSERT_TRUE(view.ok()) << view.status();
  PointSet target;
  target.points = view->points;
  EstimateNormals(target, 10, Eigen::Vector3f(0, 0, 1), 1);
  ASSERT_GT(target.size(), 390u);
  // source = T^-1 * target, so target_from_source = T.
  const Eigen::Isometry3d truth = Motion(0.012, -0.008, 0.005, 6.0, Eigen::Vector3d(0.3, 1, 0.2));
  const PointSet source = Transformed(target, truth.inverse());
  auto r = RegisterPointToPlane({source, source}, {target, target}, {0.01, 0.004},
                                Eigen::Isometry3d::Identity());
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_LT(TranslationErrorMm(r->target_from_source, truth), 1.0);
  EXPECT_LT(RotationErrorDeg(r->target_from_source, truth), 0.1);
  EXPECT_GT(r->quality.fitness, 0.99);
  EXPECT_LT(r->quality.inlier_rmse, 1e-4);
}

TEST(RegistrationTest, RecoversKnownTransformOnPairwiseKinectView) {
  REQUIRE_SHARED(kData + "/pcl_data/pairwise/capture0003.pcd");
  auto view = LoadPcdView(kData + "/pcl_data/pairwise/capture0003.pcd");
  ASSERT_TRUE(view.ok()) << view.status();
  PreprocessOptions po;
  po.icp_levels = {0.05, 0.02};
  auto pv = Preprocess(*view, po);
  ASSERT_TRUE(pv.ok()) << pv.status();
  ASSERT_GT(pv->fine.size(), 20000u);
  EXPECT_TRUE(pv->fine.has_normals());
  const Eigen::Isometry3d truth = Motion(0.04, 0.015, -0.03, 3.0, Eigen::Vector3d(0.1, 1, 0.05));
  std::vector<PointSet> source;
  for (const auto& l : pv->levels) source.push_back(Transformed(l, truth.inverse()));
  auto r = RegisterPointToPlane(source, pv->levels, po.icp_levels, Eigen::Isometry3d::Identity());
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_LT(TranslationErrorMm(r->target_from_source, truth), 1.0);
  EXPECT_LT(RotationErrorDeg(r->target_from_source, truth), 0.1);
  EXPECT_TRUE(r->quality.converged);
}

TEST(RegistrationTest, PreprocessingRemovesOutliersAndSmooths) {
  REQUIRE_SHARED(kData + "/pcl/bun0.pcd");
  auto view = LoadPcdView(kData + "/pcl/bun0.pcd");
  ASSERT_TRUE(view.ok());
  PointSet cloud;
  cloud.points = view->points;
  const std::size_t n = cloud.size();
  for (int i = 0; i < 5; ++i) cloud.points.emplace_back(0.5f + 0.1f * i, 0.5f, 0.5f);  // far strays
  PointSet kept = RemoveStatisticalOutliers(cloud, 8, 2.0);
  for (const auto& p : kept.points) EXPECT_LT(p.x(), 0.4f);
  EXPECT_GT(kept.size(), n * 9 / 10);
  // Noise added along z is reduced by MLS.
  PointSet noisy;
  std::mt19937 rng(3);
  std::normal_distribution<float> noise(0.f, 0.002f);
  for (int i = 0; i < 40; ++i)
    for (int j = 0; j < 40; ++j)
      noisy.points.emplace_back(0.005f * i, 0.005f * j, 1.0f + noise(rng));
  PointSet smooth = SmoothMls(noisy, 0.03, 1);
  ASSERT_GT(smooth.size(), 1000u);
  double before = 0, after = 0;
  for (const auto& p : noisy.points) before += (p.z() - 1.0) * (p.z() - 1.0);
  for (const auto& p : smooth.points) after += (p.z() - 1.0) * (p.z() - 1.0);
  EXPECT_LT(after / smooth.size(), 0.25 * before / noisy.size());
  PreprocessOptions bad;
  bad.voxel_size = 0;
  EXPECT_NE(bad.Validate().message().find("voxel_size"), std::string::npos);
}

TEST(RegistrationTest, PoseGraphRemovesDriftAndPrunesAWrongLoop) {
  // A square loop of 12 views; odometry edges carry a yaw bias, one loop edge
  // is exact and one is wrong by 40 cm.
  const int n = 12;
  std::vector<Eigen::Isometry3d> truth(n);
  for (int i = 0; i < n; ++i) {
    const double a = 2 * M_PI * i / n;
    truth[i] = Eigen::Translation3d(std::cos(a), std::sin(a), 0) *
               Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ());
  }
  std::vector<PoseEdge> edges;
  const Eigen::Isometry3d bias = Motion(0.01, 0.0, 0.0, 1.0, Eigen::Vector3d::UnitZ());
  for (int i = 1; i < n; ++i) {
    PoseEdge e;
    e.i = i - 1;
    e.j = i;
    e.i_from_j = truth[i - 1].inverse() * truth[i] * bias;
    edges.push_back(e);
  }
  PoseEdge loop;
  loop.i = 0;
  loop.j = n - 1;
  loop.i_from_j = truth[0].inverse() * truth[n - 1];
  loop.loop = true;
  edges.push_back(loop);
  PoseEdge wrong;
  wrong.i = 2;
  wrong.j = 8;
  wrong.i_from_j = Motion(0.4, 0, 0, 0, Eigen::Vector3d::UnitZ()) * truth[2].inverse() * truth[8];
  wrong.loop = true;
  wrong.information *= 0.05;  // weaker, as a poor ICP pair would be
  edges.push_back(wrong);
  std::vector<Eigen::Isometry3d> poses(n);
  poses[0] = truth[0];
  for (int i = 1; i < n; ++i) poses[i] = poses[i - 1] * edges[i - 1].i_from_j;
  auto before = AbsoluteTrajectoryError(poses, truth);
  ASSERT_TRUE(before.ok());
  auto s = OptimisePoseGraph(poses, edges);
  ASSERT_TRUE(s.ok()) << s.status();
  auto after = AbsoluteTrajectoryError(poses, truth);
  ASSERT_TRUE(after.ok());
  EXPECT_EQ(s->pruned_edges, 1);
  EXPECT_LT(after->rmse, 0.3 * before->rmse) << before->rmse << " -> " << after->rmse;
  EXPECT_LT(s->final_cost, s->initial_cost);
  for (const auto& e : edges) EXPECT_FALSE(e.i == 2 && e.j == 8);
}

TEST(RegistrationTest, AteIsZeroForARigidlyMovedCopyAndKnownOtherwise) {
  std::vector<Eigen::Isometry3d> truth, moved;
  const Eigen::Isometry3d g = Motion(1, 2, 3, 40, Eigen::Vector3d(1, 1, 0));
  for (int i = 0; i < 10; ++i) {
    truth.push_back(Motion(0.1 * i, 0.05 * i * i, 0.01 * i, 3.0 * i, Eigen::Vector3d::UnitZ()));
    moved.push_back(g * truth.back());
  }
  auto zero = AbsoluteTrajectoryError(moved, truth);
  ASSERT_TRUE(zero.ok());
  EXPECT_LT(zero->rmse, 1e-9);
  // One pose pushed 10 cm away: error is mostly on it.
  moved[5].translation() += g.linear() * Eigen::Vector3d(0, 0, 0.1);
  auto one = AbsoluteTrajectoryError(moved, truth);
  ASSERT_TRUE(one.ok());
  EXPECT_GT(one->max, 0.07);
  EXPECT_NEAR(one->rmse, 0.1 / std::sqrt(10.0), 0.01);
  EXPECT_FALSE(AbsoluteTrajectoryError(moved, {truth[0]}).ok());
}

TEST(RegistrationTest, FeatureGuessOnTumFramesIsNearTruth) {
  REQUIRE_SHARED(kData + "/tum_fr1_desk");
  auto cap = Capture::Open(kData + "/tum_fr1_desk");
  ASSERT_TRUE(cap.ok());
  auto v0 = cap->LoadView(0), v6 = cap->LoadView(6);
  ASSERT_TRUE(v0.ok() && v6.ok());
  const ViewFeatures f0 = ExtractFeatures(*v0), f6 = ExtractFeatures(*v6);
  ASSERT_GT(f0.points.size(), 200u);
  auto guess = FeatureGuess(f6, f0);
  ASSERT_TRUE(guess.has_value());
  const Eigen::Isometry3d truth = v0->info.truth->inverse() * *v6->info.truth;
  EXPECT_LT(TranslationErrorMm(*guess, truth), 30.0);
  EXPECT_LT(RotationErrorDeg(*guess, truth), 2.0);
}

TEST(RegistrationTest, ImportOfTumDeskBeatsIdentityAndRecordsInKb) {
  REQUIRE_SHARED(kData + "/tum_fr1_desk");
  const fs::path out =
      fs::temp_directory_path() /
      ("somkb_import_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()));
  fs::remove_all(out);
  ImportOptions opt;
  opt.out_dir = out.string();
  auto r = ImportCapture(kData + "/tum_fr1_desk", opt);
  ASSERT_TRUE(r.ok()) << r.status();
  ASSERT_EQ(r->poses.size(), 9u);
  // "No motion" (all poses equal) has an ATE of the truth's spread about its mean.
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& f : r->frames) mean += f.truth->translation();
  mean /= 9.0;
  double spread = 0;
  for (const auto& f : r->frames) spread += (f.truth->translation() - mean).squaredNorm();
  spread = std::sqrt(spread / 9.0);
  ASSERT_GE(r->ate_rmse, 0.0);
  EXPECT_LT(r->ate_rmse, 0.5 * spread) << "ATE " << r->ate_rmse << " vs identity " << spread;
  EXPECT_LT(r->ate_rmse, 0.015);
  for (const auto& p : r->pairs) {
    if (!p.loop) {
      EXPECT_TRUE(p.accepted) << p.source << "->" << p.target;
    }
  }
  // Files: trajectory (one line per view, rgb timestamps), PLY, PCD readable back.
  std::ifstream traj(out / "trajectory.txt");
  std::string line;
  std::vector<double> stamps;
  while (std::getline(traj, line)) {
    if (line.empty() || line[0] == '#') continue;
    stamps.push_back(std::stod(line.substr(0, line.find(' '))));
  }
  ASSERT_EQ(stamps.size(), 9u);
  EXPECT_NEAR(stamps[0], 1305031453.359684, 1e-5);
  auto merged = LoadPcdView((out / "cloud.pcd").string());
  ASSERT_TRUE(merged.ok()) << merged.status();
  EXPECT_EQ(merged->points.size(), r->merged_points);
  EXPECT_EQ(merged->colors.size(), r->merged_points);
  std::ifstream ply(out / "cloud.ply", std::ios::binary);
  std::string header((std::istreambuf_iterator<char>(ply)), {});
  EXPECT_NE(header.find("element vertex " + std::to_string(r->merged_points)), std::string::npos);

  // KB: one timed camera perception per view, in perceive/3's shape.
  auto opened = reason::KnowledgeBase::OpenMemory();
  ASSERT_TRUE(opened.ok()) << opened.status();
  reason::KnowledgeBase& kb = **opened;
  auto rec = RecordImport(kb, *r, opt, "desk");
  ASSERT_TRUE(rec.ok()) << rec.status();
  EXPECT_EQ(rec->perceptions.size(), 9u);
  const std::string ko = "http://knowrob.org/kb/knowrob.owl#";
  store::Snapshot snap = kb.store().GetSnapshot();
  auto acted = snap.LookupIri(ko + "objectActedOn");
  auto camera = snap.LookupIri(ko + "Camera_desk");
  ASSERT_TRUE(acted && camera);
  EXPECT_EQ(snap.Count(store::QuadPattern{.p = *acted, .o = *camera}), 9u);
  auto latest = snap.LookupIri(ko + "latestDetectionOfObject");
  ASSERT_TRUE(latest);
  EXPECT_EQ(snap.Count(store::QuadPattern{.s = *camera, .p = *latest}), 1u);
  EXPECT_EQ(rec->perceptions[0], ko + "SemanticMapPerception_Camera_desk_1305031453.359684");
  auto m03 = snap.LookupIri(ko + "m03");
  auto matrix = snap.LookupIri(ko + "RotationMatrix3D_Camera_desk_1305031453.359684");
  ASSERT_TRUE(m03 && matrix);
  double x = 0;
  snap.Scan(store::QuadPattern{.s = *matrix, .p = *m03}, [&](const store::Quad& q) {
    x = snap.Get(q.o).AsDouble().value_or(1e9);
    return false;
  });
  EXPECT_NEAR(x, r->poses[0].translation().x(), 1e-9);
  // What the import wrote is what reason reads: the camera's pose at view 4.
  auto pose = kb.AskAll("object_pose_at_time('" + rec->camera_iri + "', " +
                        std::to_string(r->frames[4].timestamp + 1e-3) + ", P), nth0(7, P, Y)");
  ASSERT_TRUE(pose.ok()) << pose.status();
  ASSERT_EQ(pose->size(), 1u);
  EXPECT_NEAR(pose->front().bindings.back().value.real, r->poses[4].translation().y(), 1e-9);
  // A second import of the same name gets its own IRIs.
  auto again = RecordImport(kb, *r, opt, "desk");
  ASSERT_TRUE(again.ok()) << again.status();
  EXPECT_NE(again->capture_iri, rec->capture_iri);
  fs::remove_all(out);
}

}  // namespace
}  // namespace somkb::mapping
