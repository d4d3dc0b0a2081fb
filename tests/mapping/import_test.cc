// SPDX-License-Identifier: BSD-3-Clause
//
// Readers and import on generated folders: the simulator's capture (camera.json,
// odometry.txt as the pose guess), TUM association at the 20 ms boundary,
// TUM's default intrinsics chosen by flag, binary PCDs (organised, rgb, VIEWPOINT),
// handheld import without a pose guess, and what an import records in the KB.
#include "somkb/mapping/import.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "mapping/test_util.h"
#include "somkb/mapping/capture.h"
#include "somkb/mapping/import_kb.h"
#include "somkb/mapping/registration.h"
#include "somkb/reason/knowledge_base.h"
#include "somkb/sim/simulator.h"
#include "somkb/store/snapshot.h"
#include "somkb/store/triple_store.h"

namespace somkb::mapping {
namespace {
namespace fs = std::filesystem;

const std::string kData = std::string(SOMKB_SHARED_DIR) + "/data";
const std::string kKo = "http://knowrob.org/kb/knowrob.owl#";

using sim::CameraPathKind;
using sim::SimulateCapture;
using sim::SimulatorOptions;
using somkb::mapping::test_support::TempDir;

SimulatorOptions SmallSim(const fs::path& out, int width, int frames) {
  return test_support::SmallSimOptions(out, width, frames, 5, 0);
}

std::vector<StampedPose> MustRead(const fs::path& file) {
  auto t = ReadTumTrajectory(file.string());
  EXPECT_TRUE(t.ok()) << t.status();
  return t.ok() ? *t : std::vector<StampedPose>{};
}

TEST(ImportTest, SimulatorFolderIsReadWithCameraJsonOdometryAndTruth) {
  TempDir dir("simreader");
  const fs::path cap_dir = dir.path() / "cap";
  const SimulatorOptions o = SmallSim(cap_dir, 160, 3);
  ASSERT_TRUE(SimulateCapture(o).ok());
  auto cap = Capture::Open(cap_dir.string());
  ASSERT_TRUE(cap.ok()) << cap.status();
  EXPECT_EQ(cap->kind(), CaptureKind::kSimulator);
  EXPECT_EQ(cap->intrinsics_source(), "camera.json");
  EXPECT_DOUBLE_EQ(cap->intrinsics().fx, o.intrinsics.fx);
  EXPECT_DOUBLE_EQ(cap->intrinsics().cy, o.intrinsics.cy);
  EXPECT_EQ(cap->intrinsics().width, 160);
  EXPECT_DOUBLE_EQ(cap->depth_scale(), 5000.0);
  ASSERT_EQ(cap->size(), 3u);
  ASSERT_TRUE(cap->has_pose_guess());
  ASSERT_TRUE(cap->has_truth());
  // The pose guess is odometry.txt's row and the truth groundtruth.txt's, at the rgb time.
  const auto odo = MustRead(cap_dir / "odometry.txt");
  const auto gt = MustRead(cap_dir / "groundtruth.txt");
  ASSERT_EQ(odo.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    const FrameInfo& f = cap->frames()[i];
    EXPECT_NEAR(f.timestamp, odo[i].timestamp, 1e-6);
    EXPECT_LT((f.pose_guess->translation() - odo[i].pose.translation()).norm(), 1e-5);
    EXPECT_LT((f.truth->translation() - gt[i].pose.translation()).norm(), 1e-5);
  }
  // The odometry drifts: the last view's guess is not its truth.
  EXPECT_GT(
      (cap->frames()[2].pose_guess->translation() - cap->frames()[2].truth->translation()).norm(),
      1e-4);
  // Back-projection uses camera.json: a pixel's point projects back onto it.
  auto view = cap->LoadView(1);
  ASSERT_TRUE(view.ok()) << view.status();
  ASSERT_TRUE(view->organised());
  EXPECT_EQ(view->width, 160);
  std::size_t checked = 0;
  for (int v = 0; v < view->height; v += 7) {
    for (int u = 0; u < view->width; u += 7) {
      const Eigen::Vector3f& p =
          view->points[static_cast<std::size_t>(v) * 160 + static_cast<std::size_t>(u)];
      if (!p.allFinite()) continue;
      EXPECT_NEAR(o.intrinsics.fx * p.x() / p.z() + o.intrinsics.cx, u, 1e-3);
      EXPECT_NEAR(o.intrinsics.fy * p.y() / p.z() + o.intrinsics.cy, v, 1e-3);
      ++checked;
    }
  }
  EXPECT_GT(checked, 200u);
}

TEST(ImportTest, TumAssociationTakesPairsWithin20MsOnly) {
  TempDir dir("assoc");
  // rgb 1 has depth 19 ms away (taken), rgb 2 has its nearest depth 21 ms away
  // (not taken), rgb 3 is exact; greedy one-to-one as TUM's associate.py.
  std::ofstream(dir.path() / "rgb.txt")
      << "# color images\n100.000 rgb/1.png\n101.000 rgb/2.png\n102.000 rgb/3.png\n";
  std::ofstream(dir.path() / "depth.txt")
      << "# depth maps\n100.019 depth/1.png\n101.021 depth/2.png\n102.000 depth/3.png\n";
  auto cap = Capture::Open(dir.path().string());
  ASSERT_TRUE(cap.ok()) << cap.status();
  ASSERT_EQ(cap->size(), 2u);
  EXPECT_NEAR(cap->frames()[0].timestamp, 100.0, 1e-9);
  EXPECT_EQ(fs::path(cap->frames()[0].depth_path).filename(), "1.png");
  EXPECT_NEAR(cap->frames()[1].timestamp, 102.0, 1e-9);
  EXPECT_EQ(fs::path(cap->frames()[1].depth_path).filename(), "3.png");
  // A wider window (an option) takes the third pair too.
  CaptureOptions wide;
  wide.max_association_dt = 0.025;
  auto all = Capture::Open(dir.path().string(), wide);
  ASSERT_TRUE(all.ok());
  EXPECT_EQ(all->size(), 3u);
}

TEST(ImportTest, TumDefaultsByFlagAndCameraJsonWins) {
  TempDir dir("defaults");
  std::ofstream(dir.path() / "rgb.txt") << "100.000 rgb/1.png\n";
  std::ofstream(dir.path() / "depth.txt") << "100.001 depth/1.png\n";
  struct Case {
    TumCamera camera;
    double fx, fy, cx, cy;
    const char* name;
  };
  // TUM's file_formats page: fr1 517.3/516.5/318.6/255.3, fr2 520.9/521.0/325.1/249.7,
  // fr3 535.4/539.2/320.1/247.6.
  for (const Case& c : {Case{TumCamera::kFreiburg1, 517.3, 516.5, 318.6, 255.3, "freiburg1"},
                        Case{TumCamera::kFreiburg2, 520.9, 521.0, 325.1, 249.7, "freiburg2"},
                        Case{TumCamera::kFreiburg3, 535.4, 539.2, 320.1, 247.6, "freiburg3"}}) {
    CaptureOptions opt;
    opt.tum_camera = c.camera;
    auto cap = Capture::Open(dir.path().string(), opt);
    ASSERT_TRUE(cap.ok()) << cap.status();
    EXPECT_NEAR(cap->intrinsics().fx, c.fx, 0.05);
    EXPECT_NEAR(cap->intrinsics().fy, c.fy, 0.05);
    EXPECT_NEAR(cap->intrinsics().cx, c.cx, 0.05);
    EXPECT_NEAR(cap->intrinsics().cy, c.cy, 0.05);
    EXPECT_NE(cap->intrinsics_source().find(c.name), std::string::npos) << cap->intrinsics_source();
  }
  std::ofstream(dir.path() / "camera.json")
      << R"({"fx": 600.5, "fy": 601.5, "cx": 300, "cy": 200, "width": 640, "height": 480, "depth_scale": 1000})";
  CaptureOptions fr3;
  fr3.tum_camera = TumCamera::kFreiburg3;
  auto cap = Capture::Open(dir.path().string(), fr3);
  ASSERT_TRUE(cap.ok()) << cap.status();
  EXPECT_EQ(cap->intrinsics_source(), "camera.json");
  EXPECT_DOUBLE_EQ(cap->intrinsics().fx, 600.5);
  EXPECT_DOUBLE_EQ(cap->intrinsics().fy, 601.5);
  EXPECT_DOUBLE_EQ(cap->depth_scale(), 1000.0);
  // A camera.json without fx is named, with what to do.
  std::ofstream(dir.path() / "camera.json") << R"({"fy": 1, "cx": 2, "cy": 3})";
  auto bad = Capture::Open(dir.path().string());
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("camera.json"), std::string::npos) << bad.status();
}

// Writes a PCD with DATA binary: x y z and a packed colour field.
void WriteBinaryPcd(const fs::path& file,
                    int width,
                    int height,
                    const std::vector<Eigen::Vector3f>& pts,
                    const std::vector<std::uint32_t>& rgb,
                    bool rgba_uint,
                    const std::string& viewpoint) {
  std::ofstream f(file, std::ios::binary);
  f << "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z "
    << (rgba_uint ? "rgba" : "rgb") << "\nSIZE 4 4 4 4\nTYPE F F F " << (rgba_uint ? "U" : "F")
    << "\nCOUNT 1 1 1 1\nWIDTH " << width << "\nHEIGHT " << height << "\nVIEWPOINT " << viewpoint
    << "\nPOINTS " << pts.size() << "\nDATA binary\n";
  for (std::size_t i = 0; i < pts.size(); ++i) {
    f.write(reinterpret_cast<const char*>(pts[i].data()), 12);
    f.write(reinterpret_cast<const char*>(&rgb[i]), 4);
  }
}

TEST(ImportTest, ReadsBinaryPcdOrganisedAndNotWithColourAndViewpoint) {
  TempDir dir("pcd");
  const float nan = std::numeric_limits<float>::quiet_NaN();
  // Organised 2x2, one invalid point, rgb as float-packed 0x00RRGGBB.
  const std::vector<Eigen::Vector3f> pts = {
      {0.1f, 0.2f, 1.0f}, {nan, nan, nan}, {-0.1f, 0.2f, 1.5f}, {0, 0, 2.0f}};
  const std::vector<std::uint32_t> rgb = {0xff0000u, 0u, 0x00ff00u, 0x102030u};
  // VIEWPOINT tx ty tz qw qx qy qz: 90 deg about z at (1, 2, 0.5).
  const double h = std::sqrt(0.5);
  std::ostringstream vp;
  vp << "1 2 0.5 " << h << " 0 0 " << h;
  WriteBinaryPcd(dir.path() / "a.pcd", 2, 2, pts, rgb, false, vp.str());
  auto a = LoadPcdView((dir.path() / "a.pcd").string());
  ASSERT_TRUE(a.ok()) << a.status();
  EXPECT_TRUE(a->organised());
  EXPECT_EQ(a->width, 2);
  ASSERT_EQ(a->points.size(), 4u);
  EXPECT_FALSE(a->points[1].allFinite());
  EXPECT_TRUE(a->points[2].isApprox(pts[2]));
  ASSERT_EQ(a->colors.size(), 4u);
  EXPECT_EQ(a->colors[0], (std::array<std::uint8_t, 3>{255, 0, 0}));
  EXPECT_EQ(a->colors[3], (std::array<std::uint8_t, 3>{0x10, 0x20, 0x30}));
  ASSERT_TRUE(a->info.pose_guess.has_value());
  EXPECT_LT((a->info.pose_guess->translation() - Eigen::Vector3d(1, 2, 0.5)).norm(), 1e-6);
  EXPECT_LT(
      (a->info.pose_guess->linear() * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY()).norm(),
      1e-6);

  // Unorganised (HEIGHT 1), rgba as uint32.
  WriteBinaryPcd(dir.path() / "b.pcd", 3, 1, {pts[0], pts[2], pts[3]},
                 {0x0000ffu, 0x00ff00u, 0xff0000u}, true, "0 0 0 1 0 0 0");
  auto b = LoadPcdView((dir.path() / "b.pcd").string());
  ASSERT_TRUE(b.ok()) << b.status();
  EXPECT_FALSE(b->organised());
  ASSERT_EQ(b->points.size(), 3u);
  EXPECT_EQ(b->colors[0], (std::array<std::uint8_t, 3>{0, 0, 255}));
  EXPECT_TRUE(b->info.pose_guess->isApprox(Eigen::Isometry3d::Identity()));

  // A folder of them is a PCD capture whose pose guesses are the VIEWPOINTs.
  auto cap = Capture::Open(dir.path().string());
  ASSERT_TRUE(cap.ok()) << cap.status();
  EXPECT_EQ(cap->kind(), CaptureKind::kPcdFolder);
  ASSERT_EQ(cap->size(), 2u);
  EXPECT_LT((cap->frames()[0].pose_guess->translation() - Eigen::Vector3d(1, 2, 0.5)).norm(), 1e-6);

  // The merged-cloud writer's binary PCD reads back.
  PointSet s;
  s.points = {pts[0], pts[2]};
  s.colors = {{1, 2, 3}, {4, 5, 6}};
  ASSERT_TRUE(WritePcd((dir.path() / "w.pcd").string(), s).ok());
  auto w = LoadPcdView((dir.path() / "w.pcd").string());
  ASSERT_TRUE(w.ok()) << w.status();
  ASSERT_EQ(w->points.size(), 2u);
  EXPECT_TRUE(w->points[1].isApprox(pts[2]));
  EXPECT_EQ(w->colors[1], (std::array<std::uint8_t, 3>{4, 5, 6}));
}

TEST(ImportTest, RgbFloatColoursOfARealKinectPcd) {
  const std::string office = kData + "/pcl/office1.pcd";
  if (!fs::exists(office)) GTEST_SKIP() << "needs " << office;
  auto v = LoadPcdView(office);
  ASSERT_TRUE(v.ok()) << v.status();
  EXPECT_TRUE(v->organised());
  std::size_t finite = 0, coloured = 0;
  for (std::size_t i = 0; i < v->points.size(); ++i) {
    finite += v->points[i].allFinite();
    coloured += (v->colors[i][0] | v->colors[i][1] | v->colors[i][2]) != 0;
  }
  EXPECT_EQ(finite, 254456u);  // as the data README states
  EXPECT_GT(coloured, 200000u);
}

// PCL's tutorial views all carry the OpenNI grabber's VIEWPOINT, which never
// moves: it is no pose guess, so the chain registers by ICP alone (it used to be
// gated by the "guess" and rejected). Real Kinect data, no truth: quality only.
TEST(ImportTest, PairwiseKinectChainRegistersEveryStep) {
  const std::string pairwise = kData + "/pcl_data/pairwise";
  if (!fs::exists(pairwise)) GTEST_SKIP() << "needs " << pairwise;
  ImportOptions opt;
  auto r = ImportCapture(pairwise, opt);
  ASSERT_TRUE(r.ok()) << r.status();
  ASSERT_EQ(r->poses.size(), 5u);
  std::size_t sequential = 0;
  for (const auto& p : r->pairs) {
    if (p.loop) continue;
    ++sequential;
    EXPECT_TRUE(p.accepted) << p.source << "->" << p.target;
    EXPECT_GT(p.quality.fitness, 0.7) << p.source << "->" << p.target;
    EXPECT_LT(p.quality.inlier_rmse, 0.025) << p.source << "->" << p.target;
  }
  EXPECT_EQ(sequential, 4u);
  // The first view keeps its VIEWPOINT (180 deg about x), so the map is upright as PCL shows it.
  EXPECT_NEAR(r->poses[0].linear()(1, 1), -1.0, 1e-9);
  // The views do move: the estimate is not the (constant) VIEWPOINT.
  EXPECT_GT((r->poses[0].inverse() * r->poses[4]).translation().norm(), 0.05);
}

// The odometry model weighs the pose-guess edges: a ground robot's odometry
// does not drift in height or tilt (the simulator's is exact there), so with
// the planar sigmas the estimate keeps the guess's height and tilt, and a
// base move between sweeps is loose enough that ICP, not the drifted guess,
// places the next sweep. Against the old isotropic 5 mm / 0.3 deg prior.
TEST(ImportTest, PlanarOdometryModelKeepsHeightAndTiltAndLowersAte) {
  TempDir dir("odommodel");
  const fs::path cap_dir = dir.path() / "cap";
  SimulatorOptions so = SmallSim(cap_dir, 160, 24);  // 3 base poses, 2 rows of 4 views each
  ASSERT_TRUE(SimulateCapture(so).ok());
  auto run = [&](const ImportOptions& opt, double& max_dz, double& max_tilt_deg) {
    auto r = ImportCapture(cap_dir.string(), opt);
    EXPECT_TRUE(r.ok()) << r.status();
    max_dz = max_tilt_deg = 0;
    if (!r.ok()) return -1.0;
    for (std::size_t i = 0; i < r->poses.size(); ++i) {
      const Eigen::Isometry3d& t = *r->frames[i].truth;
      max_dz = std::max(max_dz, std::abs(r->poses[i].translation().z() - t.translation().z()));
      // Tilt: the angle between the estimated and true world-up seen from the camera.
      const Eigen::Vector3d up_est = r->poses[i].linear().transpose().col(2);
      const Eigen::Vector3d up_true = t.linear().transpose().col(2);
      max_tilt_deg =
          std::max(max_tilt_deg, std::acos(std::min(1.0, up_est.dot(up_true))) * 180 / M_PI);
    }
    return r->ate_rmse;
  };
  ImportOptions planar;
  ImportOptions isotropic;
  isotropic.odom_sigma = 0.005;
  isotropic.odom_sigma_deg = 0.3;
  isotropic.odom_drift_per_m = isotropic.odom_drift_deg_per_m = 0;
  isotropic.odom_vertical_sigma = isotropic.odom_tilt_sigma_deg = 0;
  isotropic.loop_gate_sigmas = 0;
  double dz_p, tilt_p, dz_i, tilt_i;
  const double ate_p = run(planar, dz_p, tilt_p);
  const double ate_i = run(isotropic, dz_i, tilt_i);
  // (At 160 px, seed 5: ATE 7.2 vs 11.5 mm, height 10 vs 45 mm, tilt 0.5 vs 1.7 deg.)
  ASSERT_GE(ate_p, 0.0);
  EXPECT_LT(ate_p, 0.01);
  EXPECT_LT(ate_p, 0.8 * ate_i);
  EXPECT_LT(dz_p, 0.5 * dz_i);
  EXPECT_LT(tilt_p, 0.5 * tilt_i);
}

// After a base move the chained guess can be off by more than the fixed loop
// gate (2 x max_guess_correction); loop_gate_sigmas widens the gate to that
// many odometry sigmas accumulated between the two views, so loops across the
// move are tried against a gate that matches the drift. It is off by default:
// the wider gate also admits loops ICP slid along the cabinet fronts (here the
// ATE rises, 31 -> 39 mm; on the 60-frame sweep of seed 2 it falls, 27 -> 10 mm).
TEST(ImportTest, LoopGateWidensWithTheOdometryDriftAcrossABaseMove) {
  TempDir dir("loopgate");
  const fs::path cap_dir = dir.path() / "cap";
  SimulatorOptions so = SmallSim(cap_dir, 160, 24);  // 3 base poses of 8 views
  so.odom_drift = 0.15;  // a base move's guess is then off by several cm
  ASSERT_TRUE(SimulateCapture(so).ok());
  auto run = [&](double sigmas, std::size_t& kept, std::size_t& across) {
    ImportOptions opt;
    opt.loop_gate_sigmas = sigmas;
    opt.odom_drift_per_m = 0.15;  // the importer is told the drift
    opt.odom_drift_deg_per_m = 3.75;
    auto r = ImportCapture(cap_dir.string(), opt);
    EXPECT_TRUE(r.ok()) << r.status();
    kept = across = 0;
    if (!r.ok()) return;
    for (const auto& p : r->pairs) {
      if (!p.loop || !p.accepted) continue;
      ++kept;
      across += p.source / 8 != p.target / 8;
    }
  };
  std::size_t kept_fixed, across_fixed, kept_wide, across_wide;
  run(0.0, kept_fixed, across_fixed);
  run(2.0, kept_wide, across_wide);
  // (3 loops kept with the fixed gate, all across a move; 11 with the wide one.)
  EXPECT_GT(across_wide, across_fixed + 3);
  EXPECT_GE(kept_wide - across_wide,
            kept_fixed - across_fixed);  // loops within a base pose are unaffected
}

// Handheld mode: no pose guess, so each step starts from ORB matches (visual
// features) and is refined by dense ICP; the trajectory must follow the truth.
TEST(ImportTest, HandheldWithoutPoseGuessFollowsTheTruthAndIsRecordedInTheKb) {
  TempDir dir("handheld");
  const fs::path cap_dir = dir.path() / "cap";
  // The walk spans the kitchen whatever the frame count: 60 frames make steps
  // of a few cm as a hand-held camera at 30 Hz would; the first 8 are imported.
  SimulatorOptions so = SmallSim(cap_dir, 160, 60);
  so.path = CameraPathKind::kHandheld;
  ASSERT_TRUE(SimulateCapture(so).ok());
  ImportOptions opt;
  opt.capture.max_frames = 8;
  opt.use_pose_guess = false;
  opt.out_dir = (dir.path() / "out").string();
  auto r = ImportCapture(cap_dir.string(), opt);
  ASSERT_TRUE(r.ok()) << r.status();
  ASSERT_EQ(r->poses.size(), 8u);
  // The true motion spans decimetres; the estimate is within a few cm of it.
  std::vector<Eigen::Isometry3d> truth;
  for (const auto& f : r->frames) truth.push_back(*f.truth);
  const double travelled = (truth.front().inverse() * truth.back()).translation().norm();
  EXPECT_GT(travelled, 0.05);
  ASSERT_GE(r->ate_rmse, 0.0);
  EXPECT_LT(r->ate_rmse, 0.02) << "travelled " << travelled;
  std::size_t sequential = 0;
  for (const auto& p : r->pairs) {
    if (p.loop) continue;
    ++sequential;
    EXPECT_TRUE(p.accepted) << p.source << "->" << p.target << " fitness " << p.quality.fitness;
    EXPECT_GT(p.quality.fitness, 0.3);
    EXPECT_GT(p.quality.overlap, 0.3);
  }
  EXPECT_EQ(sequential, 7u);

  // The KB record: the capture with its parameters, one timed perception per
  // view with its pose, and each pair's registration quality.
  auto opened = reason::KnowledgeBase::OpenMemory();
  ASSERT_TRUE(opened.ok()) << opened.status();
  reason::KnowledgeBase& kb = **opened;
  auto rec = RecordImport(kb, *r, opt, "hand");
  ASSERT_TRUE(rec.ok()) << rec.status();
  store::Snapshot snap = kb.store().GetSnapshot();
  const std::string so_ns(kSomkbOntology);
  auto cap = snap.LookupIri(rec->capture_iri);
  ASSERT_TRUE(cap);
  auto literal = [&](const std::string& s, const std::string& p) -> std::optional<double> {
    auto si = snap.LookupIri(s), pi = snap.LookupIri(p);
    if (!si || !pi) return std::nullopt;
    std::optional<double> out;
    snap.Scan(store::QuadPattern{.s = *si, .p = *pi}, [&](const store::Quad& q) {
      out = snap.Get(q.o).AsDouble();
      return false;
    });
    return out;
  };
  EXPECT_EQ(literal(rec->capture_iri, so_ns + "voxelSize"), opt.preprocess.voxel_size);
  EXPECT_EQ(literal(rec->capture_iri, so_ns + "mergeVoxelSize"), opt.merge_voxel);
  EXPECT_EQ(literal(rec->capture_iri, so_ns + "maxDepth"), opt.preprocess.max_depth);
  EXPECT_EQ(literal(rec->capture_iri, so_ns + "viewCount"), 8.0);
  EXPECT_NEAR(literal(rec->capture_iri, so_ns + "absoluteTrajectoryError").value_or(-1),
              r->ate_rmse, 1e-12);
  EXPECT_EQ(literal(rec->camera_iri, so_ns + "focalLengthX"), so.intrinsics.fx);
  {
    auto cam = snap.LookupIri(rec->camera_iri), src = snap.LookupIri(so_ns + "intrinsicsSource");
    ASSERT_TRUE(cam && src);
    std::string source;
    snap.Scan(store::QuadPattern{.s = *cam, .p = *src}, [&](const store::Quad& q) {
      source = std::string(snap.Get(q.o).value);
      return false;
    });
    EXPECT_EQ(source, "camera.json");
  }
  ASSERT_EQ(rec->perceptions.size(), 8u);
  // Each perception is timed (startTime timepoint_<rgb time>) and holds the view's pose.
  auto start = snap.LookupIri(kKo + "startTime");
  auto at = snap.LookupIri(kKo + "eventOccursAt");
  ASSERT_TRUE(start && at);
  for (std::size_t i = 0; i < 8; ++i) {
    auto pt = snap.LookupIri(rec->perceptions[i]);
    ASSERT_TRUE(pt) << rec->perceptions[i];
    EXPECT_EQ(snap.Count(store::QuadPattern{.s = *pt, .p = *start}), 1u);
    std::string matrix;
    snap.Scan(store::QuadPattern{.s = *pt, .p = *at}, [&](const store::Quad& q) {
      matrix = std::string(snap.Get(q.o).value);
      return false;
    });
    ASSERT_FALSE(matrix.empty());
    EXPECT_NEAR(literal(matrix, kKo + "m13").value_or(1e9), r->poses[i].translation().y(), 1e-9);
  }
  // Registration quality: one RegistrationPair node per pair (loops too) with
  // fitness, inlier RMSE, overlap; and on each view, that of its sequential step.
  auto rdf_type = snap.LookupIri("http://www.w3.org/1999/02/22-rdf-syntax-ns#type");
  auto pair_class = snap.LookupIri(so_ns + "RegistrationPair");
  auto rmse = snap.LookupIri(so_ns + "registrationInlierRmse");
  auto fitness = snap.LookupIri(so_ns + "registrationFitness");
  ASSERT_TRUE(rdf_type && pair_class && rmse && fitness);
  EXPECT_EQ(snap.Count(store::QuadPattern{.p = *rdf_type, .o = *pair_class}), r->pairs.size());
  EXPECT_EQ(snap.Count(store::QuadPattern{.p = *rmse}), r->pairs.size() + sequential);
  EXPECT_EQ(snap.Count(store::QuadPattern{.p = *fitness}), r->pairs.size() + sequential);
  const std::string first = so_ns + "RegistrationPair_hand_1_0";
  EXPECT_NEAR(literal(first, so_ns + "registrationInlierRmse").value_or(-1),
              r->pairs[0].quality.inlier_rmse, 1e-12);
  // Written files are linked from the map.
  auto link = snap.LookupIri(kKo + "linkToMapFile");
  ASSERT_TRUE(link);
  EXPECT_EQ(snap.Count(store::QuadPattern{.p = *link}), 2u);  // cloud.ply and cloud.pcd
}

}  // namespace
}  // namespace somkb::mapping
