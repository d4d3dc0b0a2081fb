// SPDX-License-Identifier: BSD-3-Clause
//
// The capture folder as a reader sees it: TUM lists, PNGs, camera.json,
// truth.json and the opening episodes, checked against each other.
#include "somkb/sim/simulator.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "mapping/test_util.h"

namespace somkb::sim {
namespace {

namespace fs = std::filesystem;
using Eigen::Vector3d;
using nlohmann::json;

using somkb::mapping::test_support::TempDir;

SimulatorOptions SmallOptions(const fs::path& out, int width = 160) {
  return mapping::test_support::SmallSimOptions(out, width, 4, 3, 1);
}

std::string ReadText(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Non-comment lines of a TUM list, split at spaces.
std::vector<std::vector<std::string>> TumRows(const fs::path& file) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(ReadText(file));
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    std::vector<std::string> row;
    std::string f;
    while (fields >> f) row.push_back(f);
    rows.push_back(row);
  }
  return rows;
}

Eigen::Isometry3d TumPose(const std::vector<std::string>& row) {
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.translation() = Vector3d(std::stod(row[1]), std::stod(row[2]), std::stod(row[3]));
  Eigen::Quaterniond q(std::stod(row[7]), std::stod(row[4]), std::stod(row[5]), std::stod(row[6]));
  p.linear() = q.normalized().toRotationMatrix();
  return p;
}

Eigen::Isometry3d JsonPose(const json& j) {
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.translation() = Vector3d(j["position"][0], j["position"][1], j["position"][2]);
  Eigen::Quaterniond q(j["orientation"][3].get<double>(), j["orientation"][0].get<double>(),
                       j["orientation"][1].get<double>(), j["orientation"][2].get<double>());
  p.linear() = q.normalized().toRotationMatrix();
  return p;
}

std::map<std::string, std::string> AllFiles(const fs::path& root) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(root))
    if (e.is_regular_file()) files[fs::relative(e.path(), root).string()] = ReadText(e.path());
  return files;
}

TEST(SimCapture, WritesATumFolderThatReadersTake) {
  TempDir dir("tum");
  const SimulatorOptions o = SmallOptions(dir.path() / "cap");
  auto summary = SimulateCapture(o);
  ASSERT_TRUE(summary.ok()) << summary.status();
  EXPECT_EQ(summary->frames, 4);
  const fs::path cap = dir.path() / "cap";

  json camera = json::parse(ReadText(cap / "camera.json"));
  EXPECT_EQ(camera["fx"].get<double>(), o.intrinsics.fx);
  EXPECT_EQ(camera["cy"].get<double>(), o.intrinsics.cy);
  EXPECT_EQ(camera["width"].get<int>(), 160);
  EXPECT_EQ(camera["height"].get<int>(), 120);
  EXPECT_EQ(camera["depth_scale"].get<int>(), 5000);

  auto rgb = TumRows(cap / "rgb.txt"), depth = TumRows(cap / "depth.txt");
  auto truth = TumRows(cap / "groundtruth.txt"), odom = TumRows(cap / "odometry.txt");
  ASSERT_EQ(rgb.size(), 4u);
  ASSERT_EQ(depth.size(), 4u);
  ASSERT_EQ(truth.size(), 4u);
  ASSERT_EQ(odom.size(), 4u);
  for (size_t i = 0; i < 4; ++i) {
    ASSERT_EQ(rgb[i].size(), 2u);
    ASSERT_EQ(truth[i].size(), 8u);
    EXPECT_EQ(rgb[i][0], truth[i][0]);
    EXPECT_EQ(depth[i][0], rgb[i][0]);
    cv::Mat colour = cv::imread((cap / rgb[i][1]).string(), cv::IMREAD_UNCHANGED);
    cv::Mat d = cv::imread((cap / depth[i][1]).string(), cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(colour.empty()) << rgb[i][1];
    ASSERT_FALSE(d.empty()) << depth[i][1];
    EXPECT_EQ(colour.type(), CV_8UC3);
    EXPECT_EQ(d.type(), CV_16UC1);
    EXPECT_EQ(d.cols, 160);
    EXPECT_EQ(d.rows, 120);
    // Most of a kitchen view has depth, and readings are within 0.45..4.5 m.
    int readings = 0;
    for (int v = 0; v < d.rows; ++v)
      for (int u = 0; u < d.cols; ++u) {
        const uint16_t raw = d.at<uint16_t>(v, u);
        if (raw == 0) continue;
        ++readings;
        ASSERT_GE(raw, 0.45 * 5000 - 1);
        ASSERT_LE(raw, 4.5 * 5000 + 1);
      }
    EXPECT_GT(readings, 0.5 * d.total());
    if (i > 0) {
      EXPECT_GT(std::stod(rgb[i][0]), std::stod(rgb[i - 1][0]));
    }
  }
  EXPECT_EQ(odom[0], truth[0]);  // odometry starts at the true pose

  json t = json::parse(ReadText(cap / "truth.json"));
  EXPECT_EQ(t["namespace"], "http://knowrob.org/kb/knowrob.owl#");
  ASSERT_GT(t["objects"].size(), 30u);
  ASSERT_GT(t["handles"].size(), 3u);
  std::map<std::string, json> objects;
  for (const json& obj : t["objects"]) objects[obj["id"]] = obj;
  for (const json& j : t["joints"]) {
    ASSERT_TRUE(objects.count(j["parent"])) << j.dump();
    ASSERT_TRUE(objects.count(j["child"])) << j.dump();
    const std::string type = j["type"];
    EXPECT_TRUE(type == "revolute" || type == "prismatic" || type == "fixed") << type;
    EXPECT_LE(j["limits"]["lower"].get<double>(), j["limits"]["upper"].get<double>());
  }
  for (const json& h : t["handles"]) {
    EXPECT_TRUE(h["specular"].is_boolean());
    ASSERT_TRUE(objects.count(h["attached_to"]));
    EXPECT_EQ(objects[h["id"]]["parent"], h["attached_to"]);
  }
  EXPECT_EQ(summary->interactions, 1);
}

// truth.json, groundtruth.txt and the depth PNGs agree: depth pixels
// back-project into the truth box of the object they show, and every handle
// whose centre is in view and unoccluded is hit by some ray.
TEST(SimCapture, TruthValidatesAgainstTheRenderedFrames) {
  TempDir dir("truth");
  SimulatorOptions o = SmallOptions(dir.path() / "cap", 320);
  o.frames = 6;
  o.interactions = 0;
  ASSERT_TRUE(SimulateCapture(o).ok());
  const fs::path cap = dir.path() / "cap";
  json t = json::parse(ReadText(cap / "truth.json"));
  json camera = json::parse(ReadText(cap / "camera.json"));
  CameraIntrinsics in;
  in.width = camera["width"];
  in.height = camera["height"];
  in.fx = camera["fx"];
  in.fy = camera["fy"];
  in.cx = camera["cx"];
  in.cy = camera["cy"];
  auto kitchen = GenerateKitchen(o.kitchen);
  ASSERT_TRUE(kitchen.ok());
  auto renderer = SceneRenderer::Create(kitchen->primitives, kitchen->light);
  ASSERT_TRUE(renderer.ok());
  std::vector<Eigen::Isometry3d> boxes;
  std::vector<Vector3d> dims;
  for (const json& obj : t["objects"]) {
    boxes.push_back(JsonPose(obj["pose"]));
    dims.push_back(Vector3d(obj["dimensions"][0], obj["dimensions"][1], obj["dimensions"][2]));
  }
  ASSERT_EQ(boxes.size(), kitchen->objects.size());

  auto truth = TumRows(cap / "groundtruth.txt");
  auto depth_files = TumRows(cap / "depth.txt");
  int visible_handles = 0, checked_pixels = 0, specular_seen = 0;
  for (size_t f = 0; f < truth.size(); ++f) {
    const Eigen::Isometry3d cam = TumPose(truth[f]);
    cv::Mat depth = cv::imread((cap / depth_files[f][1]).string(), cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(depth.empty());
    DepthNoiseModel exact;
    exact.enabled = false;
    RenderedFrame labels = (*renderer)->Render(cam, in, exact, 0, 2);
    for (int v = 0; v < in.height; v += 2) {
      for (int u = 0; u < in.width; u += 2) {
        const double z = depth.at<uint16_t>(v, u) / 5000.0;
        const int obj = labels.object[static_cast<size_t>(v) * in.width + u];
        if (z <= 0 || obj < 0) continue;
        const Vector3d world = cam * Vector3d((u - in.cx) / in.fx * z, (v - in.cy) / in.fy * z, z);
        const Vector3d local = boxes[obj].inverse() * world;
        const double tol = 5 * 1.4e-3 * z * z + z * z / (580.0 * 0.075 * 8) + 0.001;
        ASSERT_LT((local.cwiseAbs() - 0.5 * dims[obj]).maxCoeff(), tol)
            << "frame " << f << " pixel " << u << "," << v << " of " << t["objects"][obj]["id"];
        ++checked_pixels;
      }
    }
    for (const json& h : t["handles"]) {
      const int index = kitchen->FindObject(h["id"]);
      ASSERT_GE(index, 0);
      const Vector3d centre = JsonPose(h["pose"]).translation();
      const Vector3d c = cam.inverse() * centre;
      if (c.z() < 0.3) continue;
      const double u = in.fx * c.x() / c.z() + in.cx, v = in.fy * c.y() / c.z() + in.cy;
      if (u < 2 || v < 2 || u > in.width - 3 || v > in.height - 3) continue;
      const RayHit hit = (*renderer)->Cast(cam.translation(), centre - cam.translation());
      if (hit.primitive < 0 || (*renderer)->primitives()[hit.primitive].object != index)
        continue;  // occluded
      ++visible_handles;
      bool seen = false, has_depth = false;
      for (int dv = -2; dv <= 2; ++dv)
        for (int du = -2; du <= 2; ++du) {
          const int uu = static_cast<int>(std::lround(u)) + du,
                    vv = static_cast<int>(std::lround(v)) + dv;
          const size_t i = static_cast<size_t>(vv) * in.width + uu;
          if (labels.object[i] != index) continue;
          seen = true;
          has_depth = has_depth || depth.at<uint16_t>(vv, uu) > 0;
        }
      EXPECT_TRUE(seen) << h["id"] << " is in view in frame " << f << " but no ray hit it";
      if (h["specular"].get<bool>()) {
        ++specular_seen;
        EXPECT_FALSE(has_depth) << h["id"] << " is specular but has depth in frame " << f;
      }
    }
  }
  EXPECT_GT(visible_handles, 0);
  EXPECT_GT(checked_pixels, 10000);
  (void)specular_seen;
}

TEST(SimCapture, SpecularHandlesAreHolesInDepthButVisibleInColour) {
  // Look straight at every handle from 0.9 m: chrome ones have colour and
  // no depth; the others mostly have depth.
  KitchenOptions ko;
  ko.seed = 8;
  ko.cabinets = 4;
  auto kitchen = GenerateKitchen(ko);
  ASSERT_TRUE(kitchen.ok());
  auto renderer = SceneRenderer::Create(kitchen->primitives, kitchen->light);
  ASSERT_TRUE(renderer.ok());
  CameraIntrinsics in;
  in.width = 160;
  in.height = 120;
  in.fx = in.fy = 262.5;  // a narrow view: handles cover many pixels
  in.cx = 79.5;
  in.cy = 59.5;
  int specular = 0, diffuse = 0;
  for (const Handle& h : kitchen->handles) {
    const Vector3d c = kitchen->objects[h.object].pose.translation();
    const Eigen::Isometry3d cam = LookAt(c + Vector3d(0.15, 0.9, 0.2), c);
    RenderedFrame f = (*renderer)->Render(cam, in, DepthNoiseModel(), 1, 2);
    int pixels = 0, readings = 0, dark = 0;
    for (size_t i = 0; i < f.object.size(); ++i) {
      if (f.object[i] != h.object) continue;
      ++pixels;
      readings += f.depth[i] > 0;
      dark += f.rgb[3 * i] + f.rgb[3 * i + 1] + f.rgb[3 * i + 2] < 30;
    }
    ASSERT_GT(pixels, 5) << kitchen->objects[h.object].id;
    if (h.specular) {
      ++specular;
      EXPECT_EQ(readings, 0) << kitchen->objects[h.object].id;
      EXPECT_EQ(dark, 0) << kitchen->objects[h.object].id;
    } else {
      ++diffuse;
      EXPECT_GT(readings, pixels / 3) << kitchen->objects[h.object].id;
    }
  }
  EXPECT_GT(specular, 0);
  EXPECT_GT(diffuse, 0);
}

TEST(SimCapture, SameSeedGivesIdenticalBytes) {
  TempDir dir("determinism");
  SimulatorOptions a = SmallOptions(dir.path() / "a");
  a.frames = 2;
  SimulatorOptions b = a;
  b.out = (dir.path() / "b").string();
  b.threads = 1;
  ASSERT_TRUE(SimulateCapture(a).ok());
  ASSERT_TRUE(SimulateCapture(b).ok());
  const auto fa = AllFiles(dir.path() / "a"), fb = AllFiles(dir.path() / "b");
  ASSERT_GT(fa.size(), 10u);
  ASSERT_EQ(fa.size(), fb.size());
  for (const auto& [name, bytes] : fa) {
    ASSERT_TRUE(fb.count(name)) << name;
    EXPECT_TRUE(bytes == fb.at(name)) << name << " differs between two runs with the same seed";
  }
  SimulatorOptions c = a;
  c.out = (dir.path() / "c").string();
  c.kitchen.seed = 4;
  ASSERT_TRUE(SimulateCapture(c).ok());
  EXPECT_NE(ReadText(dir.path() / "a" / "truth.json"), ReadText(dir.path() / "c" / "truth.json"));
}

TEST(SimCapture, BadKnobsAreRefusedBeforeAnyFileIsWritten) {
  TempDir dir("bad");
  const fs::path out = dir.path() / "out";
  auto refused = [&](SimulatorOptions o, const std::string& field) {
    auto r = SimulateCapture(o);
    ASSERT_FALSE(r.ok()) << field;
    EXPECT_NE(r.status().message().find(field), std::string::npos) << r.status();
    EXPECT_FALSE(fs::exists(out)) << field << ": the output folder was created";
  };
  SimulatorOptions o = SmallOptions(out);
  o.kitchen.cabinets = 0;
  refused(o, "cabinets");
  o = SmallOptions(out);
  o.kitchen.room_width = -3;
  refused(o, "room_width");
  o = SmallOptions(out);
  o.kitchen.room_height = 1.0;
  refused(o, "room_height");
  o = SmallOptions(out);
  o.frames = -1;
  refused(o, "frames");
  o = SmallOptions(out);
  o.intrinsics.width = 0;
  refused(o, "image size");
  o = SmallOptions(out);
  o.odom_drift = -0.1;
  refused(o, "odom");

  // An output folder that cannot be made (its parent is a file).
  std::ofstream(dir.path() / "plain.txt") << "not a folder";
  o = SmallOptions(dir.path() / "plain.txt" / "cap");
  auto r = SimulateCapture(o);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("not a folder"), std::string::npos) << r.status();
  EXPECT_EQ(ReadText(dir.path() / "plain.txt"), "not a folder");

  // A folder holding other files is left alone unless --overwrite.
  fs::create_directories(out);
  std::ofstream(out / "notes.txt") << "mine";
  o = SmallOptions(out);
  o.frames = 1;
  o.interactions = 0;
  r = SimulateCapture(o);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kAlreadyExists);
  EXPECT_EQ(std::distance(fs::directory_iterator(out), fs::directory_iterator()), 1);
  o.overwrite = true;
  ASSERT_TRUE(SimulateCapture(o).ok());
  EXPECT_EQ(ReadText(out / "notes.txt"), "mine");
  EXPECT_TRUE(fs::exists(out / "truth.json"));
}

TEST(SimCapture, OpeningEpisodeHasBothStatesAndTheHandleTrajectory) {
  TempDir dir("episode");
  SimulatorOptions o = SmallOptions(dir.path() / "cap");
  o.frames = 1;
  o.interactions = 2;
  auto summary = SimulateCapture(o);
  ASSERT_TRUE(summary.ok()) << summary.status();
  ASSERT_EQ(summary->interaction_ids.size(), 2u);
  const fs::path cap = dir.path() / "cap";
  json t = json::parse(ReadText(cap / "truth.json"));
  std::map<std::string, json> objects;
  for (const json& obj : t["objects"]) objects[obj["id"]] = obj;
  std::set<std::string> types;
  for (const std::string& id : summary->interaction_ids) {
    const fs::path e = cap / "interactions" / id;
    json episode = json::parse(ReadText(e / "episode.json"));
    EXPECT_EQ(episode["object"], id);
    types.insert(episode["type"].get<std::string>());
    auto rgb = TumRows(e / "rgb.txt"), depth = TumRows(e / "depth.txt"),
         cams = TumRows(e / "groundtruth.txt");
    ASSERT_EQ(rgb.size(), 2u);
    ASSERT_EQ(cams.size(), 2u);
    EXPECT_TRUE(TumPose(cams[0]).isApprox(TumPose(cams[1]), 1e-9))
        << "closed and opened views differ";
    cv::Mat closed = cv::imread((e / depth[0][1]).string(), cv::IMREAD_UNCHANGED);
    cv::Mat opened = cv::imread((e / depth[1][1]).string(), cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(closed.empty());
    ASSERT_FALSE(opened.empty());
    int changed = 0;
    for (int v = 0; v < closed.rows; ++v)
      for (int u = 0; u < closed.cols; ++u)
        changed += std::abs(closed.at<uint16_t>(v, u) - opened.at<uint16_t>(v, u)) > 250;  // 5 cm
    EXPECT_GT(changed, 200) << id << ": opening changed too little of the view";

    auto traj = TumRows(e / "handle_trajectory.txt");
    auto exact = TumRows(e / "handle_trajectory_truth.txt");
    ASSERT_EQ(traj.size(), 31u);
    ASSERT_EQ(exact.size(), 31u);
    for (size_t i = 1; i < traj.size(); ++i)
      EXPECT_NEAR(std::stod(traj[i][0]) - std::stod(traj[i - 1][0]), 0.1, 1e-6);
    const std::string handle = episode["handle"];
    const Vector3d closed_handle = JsonPose(objects[handle]["pose"]).translation();
    EXPECT_LT((TumPose(exact.front()).translation() - closed_handle).norm(), 1e-5);
    EXPECT_LT((TumPose(traj.front()).translation() - closed_handle).norm(), 6 * o.trajectory_noise);
    const double moved = (TumPose(exact.back()).translation() - closed_handle).norm();
    EXPECT_GT(moved, 0.2) << id;
    double noise2 = 0;
    for (size_t i = 0; i < traj.size(); ++i)
      noise2 += (TumPose(traj[i]).translation() - TumPose(exact[i]).translation()).squaredNorm();
    const double rms = std::sqrt(noise2 / traj.size() / 3);
    EXPECT_GT(rms, 0.3 * o.trajectory_noise);
    EXPECT_LT(rms, 2.0 * o.trajectory_noise);
  }
  bool has_drawer = false;
  for (const json& j : t["joints"]) has_drawer = has_drawer || j["type"] == "prismatic";
  EXPECT_TRUE(types.count("revolute"));
  EXPECT_EQ(types.count("prismatic") > 0, has_drawer);
}

TEST(SimCapture, OdometryDriftsAsConfiguredAndPathsStayInTheRoom) {
  KitchenOptions ko;
  auto kitchen = GenerateKitchen(ko);
  ASSERT_TRUE(kitchen.ok());
  for (CameraPathKind kind : {CameraPathKind::kSweep, CameraPathKind::kHandheld}) {
    SimulatorOptions o;
    o.path = kind;
    o.frames = 30;
    o.odom_noise = 0;
    o.odom_noise_deg = 0;
    o.odom_drift = 0.05;
    o.odom_drift_deg = 5;
    auto path = MakeCameraPath(*kitchen, o);
    ASSERT_EQ(path.size(), 30u);
    EXPECT_TRUE(path.front().odometry.isApprox(path.front().camera_in_world, 1e-12));
    const Eigen::Isometry3d error = path.back().odometry * path.back().camera_in_world.inverse();
    EXPECT_NEAR(Eigen::AngleAxisd(error.rotation()).angle(), 5.0 * M_PI / 180.0, 1e-9);
    for (size_t i = 0; i < path.size(); ++i) {
      const Vector3d p = path[i].camera_in_world.translation();
      EXPECT_GT(p.y(), kitchen->front_y + 0.5);
      EXPECT_LT(p.y(), kitchen->room_size.y() - 0.3);
      EXPECT_GT(p.z(), 1.0);
      EXPECT_LT(p.z(), 1.8);
      if (i > 0) {
        EXPECT_GT(path[i].stamp, path[i - 1].stamp);
        const Eigen::Isometry3d step =
            path[i - 1].camera_in_world.inverse() * path[i].camera_in_world;
        // Consecutive views overlap: small steps (base moves excepted).
        if (kind == CameraPathKind::kHandheld) {
          EXPECT_LT(step.translation().norm(), 0.2);
        }
        EXPECT_LT(Eigen::AngleAxisd(step.rotation()).angle(), 50.0 * M_PI / 180.0);
      }
    }
  }
}

}  // namespace
}  // namespace somkb::sim
