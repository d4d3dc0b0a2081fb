// SPDX-License-Identifier: BSD-3-Clause
//
// Capture readers on the real data in ../shared/data and on damaged copies.
#include "somkb/mapping/capture.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "somkb/mapping/import.h"

namespace somkb::mapping {
namespace {
namespace fs = std::filesystem;

const std::string kData = std::string(SOMKB_SHARED_DIR) + "/data";

#define REQUIRE_SHARED(path) \
  if (!fs::exists(path)) GTEST_SKIP() << "needs " << (path) << " (../shared/data absent)"

// A fresh temporary folder removed at the end of the test.
class TempDir {
 public:
  TempDir() {
    path_ = fs::temp_directory_path() /
            ("somkb_capture_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
             "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

// Copies the TUM desk folder's lists and images (small: 9 frames).
void CopyTum(const fs::path& to) {
  const fs::path from = kData + "/tum_fr1_desk";
  for (const char* f : {"rgb.txt", "depth.txt", "groundtruth.txt", "camera.yaml"})
    fs::copy_file(from / f, to / f);
  fs::copy(from / "rgb", to / "rgb");
  fs::copy(from / "depth", to / "depth");
}

TEST(CaptureTest, OpensTumDeskWithAssociationsTruthAndCameraYaml) {
  REQUIRE_SHARED(kData + "/tum_fr1_desk");
  auto cap = Capture::Open(kData + "/tum_fr1_desk");
  ASSERT_TRUE(cap.ok()) << cap.status();
  EXPECT_EQ(cap->kind(), CaptureKind::kTum);
  ASSERT_EQ(cap->size(), 9u);
  EXPECT_EQ(cap->intrinsics_source(), "camera.yaml");
  EXPECT_NEAR(cap->intrinsics().fx, 517.306408, 1e-6);
  EXPECT_TRUE(cap->has_truth());
  EXPECT_FALSE(cap->has_pose_guess());
  // associations.txt (TUM's associate.py output) pairs these exact files.
  std::ifstream assoc(kData + "/tum_fr1_desk/associations.txt");
  std::string line;
  std::size_t i = 0;
  while (std::getline(assoc, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    double trgb, tdepth;
    std::string frgb, fdepth;
    ls >> trgb >> frgb >> tdepth >> fdepth;
    ASSERT_LT(i, cap->size());
    EXPECT_NEAR(cap->frames()[i].timestamp, trgb, 1e-6);
    EXPECT_EQ(fs::path(cap->frames()[i].depth_path).filename(), fs::path(fdepth).filename());
    ++i;
  }
  EXPECT_EQ(i, 9u);
  auto view = cap->LoadView(0);
  ASSERT_TRUE(view.ok()) << view.status();
  EXPECT_TRUE(view->organised());
  EXPECT_EQ(view->colors.size(), 640u * 480u);
  std::size_t finite = 0;
  for (const auto& p : view->points) finite += p.allFinite();
  EXPECT_GT(finite, 200000u);
}

TEST(CaptureTest, TumFolderWithoutAssociationsNamesTheLists) {
  TempDir dir;
  std::ofstream(dir.path() / "rgb.txt") << "# color\n100.000 rgb/a.png\n101.000 rgb/b.png\n";
  std::ofstream(dir.path() / "depth.txt") << "# depth\n200.000 depth/a.png\n";
  auto cap = Capture::Open(dir.path().string());
  ASSERT_FALSE(cap.ok());
  EXPECT_NE(cap.status().message().find("rgb.txt"), std::string::npos) << cap.status();
  EXPECT_NE(cap.status().message().find("20 ms"), std::string::npos) << cap.status();
}

TEST(CaptureTest, MalformedListLineNamesFileAndLine) {
  TempDir dir;
  std::ofstream(dir.path() / "rgb.txt") << "# color\n100.000 rgb/a.png\nnot-a-number\n";
  std::ofstream(dir.path() / "depth.txt") << "100.001 depth/a.png\n";
  auto cap = Capture::Open(dir.path().string());
  ASSERT_FALSE(cap.ok());
  EXPECT_NE(cap.status().message().find("rgb.txt:3"), std::string::npos) << cap.status();
}

TEST(CaptureTest, TruncatedPngIsNamedAndSkipBadSkipsIt) {
  REQUIRE_SHARED(kData + "/tum_fr1_desk");
  TempDir dir;
  CopyTum(dir.path());
  auto cap = Capture::Open(dir.path().string());
  ASSERT_TRUE(cap.ok()) << cap.status();
  const std::string victim = cap->frames()[4].depth_path;
  const auto size = fs::file_size(victim);
  fs::resize_file(victim, size / 3);
  auto view = cap->LoadView(4);
  ASSERT_FALSE(view.ok());
  EXPECT_NE(view.status().message().find(victim), std::string::npos) << view.status();

  // Without --skip-bad the import fails and writes nothing.
  ImportOptions opt;
  opt.out_dir = (dir.path() / "out").string();
  opt.loop_closure = false;
  auto r = ImportCapture(dir.path().string(), opt);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find(victim), std::string::npos) << r.status();
  EXPECT_FALSE(fs::exists(dir.path() / "out" / "trajectory.txt"));
  // With it, the other 8 views are imported and the bad one reported.
  opt.skip_bad = true;
  auto s = ImportCapture(dir.path().string(), opt);
  ASSERT_TRUE(s.ok()) << s.status();
  EXPECT_EQ(s->poses.size(), 8u);
  ASSERT_EQ(s->skipped.size(), 1u);
  EXPECT_NE(s->skipped[0].find(victim), std::string::npos);
  EXPECT_TRUE(fs::exists(dir.path() / "out" / "trajectory.txt"));
}

TEST(CaptureTest, MissingColourImageIsNamed) {
  REQUIRE_SHARED(kData + "/tum_fr1_desk");
  TempDir dir;
  CopyTum(dir.path());
  auto cap = Capture::Open(dir.path().string());
  ASSERT_TRUE(cap.ok());
  fs::remove(cap->frames()[2].rgb_path);
  auto view = cap->LoadView(2);
  ASSERT_FALSE(view.ok());
  EXPECT_NE(view.status().message().find(cap->frames()[2].rgb_path), std::string::npos);
}

TEST(CaptureTest, ReadsAsciiAndBinaryCompressedPcd) {
  REQUIRE_SHARED(kData + "/pcl/bun0.pcd");
  auto bun = LoadPcdView(kData + "/pcl/bun0.pcd");
  ASSERT_TRUE(bun.ok()) << bun.status();
  EXPECT_EQ(bun->points.size(), 397u);
  EXPECT_FALSE(bun->organised());
  auto cap = LoadPcdView(kData + "/pcl_data/pairwise/capture0001.pcd");
  ASSERT_TRUE(cap.ok()) << cap.status();
  EXPECT_TRUE(cap->organised());
  std::size_t finite = 0;
  for (const auto& p : cap->points) finite += p.allFinite();
  EXPECT_GT(finite, 240000u);
  EXPECT_LT(finite, 260000u);
  // rgba (uint32) colours: the milk scene is not all black.
  auto milk = LoadPcdView(kData + "/pcl/milk_cartoon_all_small_clorox.pcd");
  ASSERT_TRUE(milk.ok()) << milk.status();
  ASSERT_EQ(milk->colors.size(), milk->points.size());
  std::size_t coloured = 0;
  for (const auto& c : milk->colors) coloured += (c[0] | c[1] | c[2]) != 0;
  EXPECT_GT(coloured, 100000u);
}

TEST(CaptureTest, PcdWhoseHeaderLiesAboutThePointCountIsNamed) {
  TempDir dir;
  const fs::path ascii = dir.path() / "lying_ascii.pcd";
  {
    std::ofstream f(ascii);
    f << "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH "
         "10\nHEIGHT 1\n"
         "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 10\nDATA ascii\n";
    for (int i = 0; i < 4; ++i) f << i * 0.1 << " 0 1\n";
  }
  auto a = LoadPcdView(ascii.string());
  ASSERT_FALSE(a.ok());
  EXPECT_NE(a.status().message().find(ascii.string()), std::string::npos) << a.status();

  REQUIRE_SHARED(kData + "/pcl_data/pairwise/capture0002.pcd");
  const fs::path binary = dir.path() / "lying_binary.pcd";
  fs::copy_file(kData + "/pcl_data/pairwise/capture0002.pcd", binary);
  fs::resize_file(binary, fs::file_size(binary) / 2);
  auto b = LoadPcdView(binary.string());
  ASSERT_FALSE(b.ok());
  EXPECT_NE(b.status().message().find(binary.string()), std::string::npos) << b.status();
}

TEST(CaptureTest, PcdFolderUsesViewpointsAndSortsByName) {
  REQUIRE_SHARED(kData + "/pcl/grabber_sequence");
  auto cap = Capture::Open(kData + "/pcl/grabber_sequence");
  ASSERT_TRUE(cap.ok()) << cap.status();
  EXPECT_EQ(cap->kind(), CaptureKind::kPcdFolder);
  ASSERT_EQ(cap->size(), 3u);
  EXPECT_TRUE(cap->has_pose_guess());
  // frame_20121214T142255.814212 -> 14:22:55.814212; frames ~0.26 s apart.
  EXPECT_NEAR(cap->frames()[0].timestamp, 14 * 3600 + 22 * 60 + 55.814212, 1e-6);
  EXPECT_NEAR(cap->frames()[1].timestamp - cap->frames()[0].timestamp, 0.254471, 1e-4);
  // VIEWPOINT 0 0 0 0 1 0 0: 180 degrees about x.
  const Eigen::Matrix3d r = cap->frames()[0].pose_guess->linear();
  EXPECT_NEAR(r(1, 1), -1.0, 1e-9);
  EXPECT_NEAR(r(2, 2), -1.0, 1e-9);
}

TEST(CaptureTest, TrajectoryRoundTripAndInterpolation) {
  TempDir dir;
  std::vector<StampedPose> poses;
  for (int i = 0; i < 5; ++i) {
    StampedPose p;
    p.timestamp = 10.0 + i;
    p.pose = Eigen::Translation3d(0.1 * i, -0.2 * i, 1.0) *
             Eigen::AngleAxisd(0.1 * i, Eigen::Vector3d::UnitZ());
    poses.push_back(p);
  }
  const std::string path = (dir.path() / "t.txt").string();
  ASSERT_TRUE(WriteTumTrajectory(path, poses).ok());
  auto back = ReadTumTrajectory(path);
  ASSERT_TRUE(back.ok()) << back.status();
  ASSERT_EQ(back->size(), 5u);
  for (int i = 0; i < 5; ++i) {
    EXPECT_NEAR(((*back)[i].pose.translation() - poses[i].pose.translation()).norm(), 0.0, 2e-6);
    EXPECT_TRUE((*back)[i].pose.linear().isApprox(poses[i].pose.linear(), 1e-5));
  }
  auto mid = InterpolatePose(*back, 12.5, 1.0);
  ASSERT_TRUE(mid.has_value());
  EXPECT_NEAR(mid->translation().x(), 0.25, 1e-5);
  EXPECT_NEAR(Eigen::AngleAxisd(mid->linear()).angle(), 0.25, 1e-4);
  EXPECT_FALSE(InterpolatePose(*back, 20.0, 0.02).has_value());
  std::ofstream(dir.path() / "bad.txt") << "1 2 3\n";
  auto bad = ReadTumTrajectory((dir.path() / "bad.txt").string());
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("bad.txt:1"), std::string::npos);
}

TEST(CaptureTest, TumCameraFlagParses) {
  EXPECT_EQ(*ParseTumCamera("fr2"), TumCamera::kFreiburg2);
  EXPECT_NEAR(TumDefaultIntrinsics(TumCamera::kFreiburg3).fx, 535.4, 1e-9);
  auto bad = ParseTumCamera("fr9");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("fr9"), std::string::npos);
}

TEST(CaptureTest, NotAFolderIsAClearError) {
  auto cap = Capture::Open("/nonexistent/somkb/capture");
  ASSERT_FALSE(cap.ok());
  EXPECT_NE(cap.status().message().find("/nonexistent/somkb/capture"), std::string::npos);
}

}  // namespace
}  // namespace somkb::mapping
