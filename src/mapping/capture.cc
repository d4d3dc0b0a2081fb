// SPDX-License-Identifier: BSD-3-Clause
//
// Capture folders: list parsing (TUM, simulator, PCD folder), association of
// rgb and depth by nearest timestamp, intrinsics, and RGB-D frame loading
// (OpenCV imgcodecs). PCD files are read in pcd_io.cc (PCL).
#include "somkb/mapping/capture.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

namespace somkb::mapping {
namespace fs = std::filesystem;

CameraIntrinsics TumDefaultIntrinsics(TumCamera camera) {
  CameraIntrinsics k;
  switch (camera) {
    case TumCamera::kFreiburg1:
      k.fx = 517.306408;
      k.fy = 516.469215;
      k.cx = 318.643040;
      k.cy = 255.313989;
      break;
    case TumCamera::kFreiburg2:
      k.fx = 520.908620;
      k.fy = 521.007327;
      k.cx = 325.141442;
      k.cy = 249.701764;
      break;
    case TumCamera::kFreiburg3:
      k.fx = 535.4;
      k.fy = 539.2;
      k.cx = 320.1;
      k.cy = 247.6;
      break;
    case TumCamera::kRosDefault:
      break;
  }
  return k;
}

Result<TumCamera> ParseTumCamera(const std::string& name) {
  if (name == "fr1" || name == "freiburg1") return TumCamera::kFreiburg1;
  if (name == "fr2" || name == "freiburg2") return TumCamera::kFreiburg2;
  if (name == "fr3" || name == "freiburg3") return TumCamera::kFreiburg3;
  if (name == "ros" || name == "default") return TumCamera::kRosDefault;
  return InvalidArgumentError("unknown TUM camera '" + name +
                              "'; use fr1, fr2, fr3 or ros (525/525/319.5/239.5)");
}

const char* CaptureKindName(CaptureKind kind) {
  switch (kind) {
    case CaptureKind::kTum:
      return "tum";
    case CaptureKind::kSimulator:
      return "simulator";
    case CaptureKind::kPcdFolder:
      return "pcd";
  }
  return "unknown";
}

bool Capture::has_truth() const {
  return !frames_.empty() && std::all_of(frames_.begin(), frames_.end(),
                                         [](const FrameInfo& f) { return f.truth.has_value(); });
}

bool Capture::has_pose_guess() const {
  return !frames_.empty() && std::all_of(frames_.begin(), frames_.end(), [](const FrameInfo& f) {
    return f.pose_guess.has_value();
  });
}

namespace {

struct ListEntry {
  double timestamp;
  std::string path;
};

// Reads "timestamp filename" lines (rgb.txt / depth.txt).
Result<std::vector<ListEntry>> ReadFileList(const fs::path& file) {
  std::ifstream in(file);
  if (!in)
    return NotFoundError(file.string() + ": cannot open; a TUM folder needs rgb.txt and depth.txt");
  std::vector<ListEntry> out;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    auto first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream ls(line);
    ListEntry e;
    if (!(ls >> e.timestamp >> e.path)) {
      return CorruptionError(file.string() + ":" + std::to_string(line_no) +
                             ": expected 'timestamp filename', got '" + line + "'");
    }
    e.path = (file.parent_path() / e.path).string();
    out.push_back(std::move(e));
  }
  std::sort(out.begin(), out.end(),
            [](const ListEntry& a, const ListEntry& b) { return a.timestamp < b.timestamp; });
  return out;
}

Eigen::Isometry3d PoseFromTq(
    double tx, double ty, double tz, double qx, double qy, double qz, double qw) {
  Eigen::Quaterniond q(qw, qx, qy, qz);
  q.normalize();
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = q.toRotationMatrix();
  pose.translation() = Eigen::Vector3d(tx, ty, tz);
  return pose;
}

Status ReadIntrinsicsJson(const fs::path& file, CameraIntrinsics& k, double& depth_scale) {
  std::ifstream in(file);
  if (!in) return NotFoundError(file.string() + ": cannot open");
  nlohmann::json j;
  try {
    in >> j;
    k.fx = j.at("fx").get<double>();
    k.fy = j.at("fy").get<double>();
    k.cx = j.at("cx").get<double>();
    k.cy = j.at("cy").get<double>();
    if (j.contains("width")) k.width = j.at("width").get<int>();
    if (j.contains("height")) k.height = j.at("height").get<int>();
    if (j.contains("depth_scale")) depth_scale = j.at("depth_scale").get<double>();
  } catch (const std::exception& e) {
    return CorruptionError(file.string() + ": not a camera file with fx, fy, cx, cy (" + e.what() +
                           "); fix it or remove it to use the defaults");
  }
  return Status::Ok();
}

// camera.yaml as TUM/ORB-SLAM style "key: value" lines.
Status ReadIntrinsicsYaml(const fs::path& file, CameraIntrinsics& k, double& depth_scale) {
  std::ifstream in(file);
  if (!in) return NotFoundError(file.string() + ": cannot open");
  std::string line;
  int line_no = 0;
  int found = 0;
  while (std::getline(in, line)) {
    ++line_no;
    auto hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    auto colon = line.find(':');
    if (colon == std::string::npos) continue;
    std::string key = line.substr(0, colon);
    key.erase(0, key.find_first_not_of(" \t"));
    key.erase(key.find_last_not_of(" \t") + 1);
    auto dot = key.rfind('.');  // "Camera.fx" as ORB-SLAM writes it
    if (dot != std::string::npos) key = key.substr(dot + 1);
    std::string value = line.substr(colon + 1);
    double v = 0;
    std::istringstream vs(value);
    if (!(vs >> v)) continue;
    if (key == "fx") {
      k.fx = v;
      ++found;
    } else if (key == "fy") {
      k.fy = v;
      ++found;
    } else if (key == "cx") {
      k.cx = v;
      ++found;
    } else if (key == "cy") {
      k.cy = v;
      ++found;
    } else if (key == "width")
      k.width = static_cast<int>(v);
    else if (key == "height")
      k.height = static_cast<int>(v);
    else if (key == "depth_scale" || key == "DepthMapFactor")
      depth_scale = v;
  }
  if (found < 4) {
    return CorruptionError(file.string() + ": needs fx, fy, cx and cy (found " +
                           std::to_string(found) +
                           " of them); fix it or remove it to use the defaults");
  }
  return Status::Ok();
}

// Seconds from PCL grabber names like frame_20121214T142255.814212.pcd.
std::optional<double> TimeFromName(const std::string& stem) {
  auto t = stem.find('T');
  if (t == std::string::npos || t < 8) return std::nullopt;
  int hh = 0, mm = 0;
  double ss = 0;
  if (std::sscanf(stem.c_str() + t + 1, "%2d%2d%lf", &hh, &mm, &ss) != 3) return std::nullopt;
  return hh * 3600.0 + mm * 60.0 + ss;
}

// Reads the VIEWPOINT of a PCD header (text lines before DATA).
Result<std::optional<Eigen::Isometry3d>> ReadPcdViewpoint(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) return NotFoundError(file.string() + ": cannot open");
  std::string line;
  for (int n = 0; n < 64 && std::getline(in, line); ++n) {
    if (line.rfind("VIEWPOINT", 0) == 0) {
      std::istringstream ls(line.substr(9));
      double tx, ty, tz, qw, qx, qy, qz;
      if (!(ls >> tx >> ty >> tz >> qw >> qx >> qy >> qz)) {
        return CorruptionError(file.string() +
                               ": VIEWPOINT needs 7 numbers (tx ty tz qw qx qy qz)");
      }
      return std::optional<Eigen::Isometry3d>(PoseFromTq(tx, ty, tz, qx, qy, qz, qw));
    }
    if (line.rfind("DATA", 0) == 0) break;
  }
  return std::optional<Eigen::Isometry3d>();
}

}  // namespace

Result<std::vector<StampedPose>> ReadTumTrajectory(const std::string& path) {
  std::ifstream in(path);
  if (!in) return NotFoundError(path + ": cannot open trajectory file");
  std::vector<StampedPose> out;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream ls(line);
    double t, tx, ty, tz, qx, qy, qz, qw;
    if (!(ls >> t >> tx >> ty >> tz >> qx >> qy >> qz >> qw)) {
      return CorruptionError(path + ":" + std::to_string(line_no) +
                             ": expected 't tx ty tz qx qy qz qw' (TUM trajectory format)");
    }
    out.push_back({t, PoseFromTq(tx, ty, tz, qx, qy, qz, qw)});
  }
  std::stable_sort(out.begin(), out.end(), [](const StampedPose& a, const StampedPose& b) {
    return a.timestamp < b.timestamp;
  });
  return out;
}

Status WriteTumTrajectory(const std::string& path, const std::vector<StampedPose>& poses) {
  std::ofstream out(path);
  if (!out) return IOError(path + ": cannot write; check the folder exists and is writable");
  out << "# timestamp tx ty tz qx qy qz qw (camera-to-world, somkb import)\n";
  char buf[256];
  for (const auto& p : poses) {
    Eigen::Quaterniond q(p.pose.linear());
    q.normalize();
    const Eigen::Vector3d t = p.pose.translation();
    std::snprintf(buf, sizeof(buf), "%.6f %.6f %.6f %.6f %.6f %.6f %.6f %.6f\n", p.timestamp, t.x(),
                  t.y(), t.z(), q.x(), q.y(), q.z(), q.w());
    out << buf;
  }
  out.close();
  if (!out) return IOError(path + ": write failed (disk full?)");
  return Status::Ok();
}

std::optional<Eigen::Isometry3d> InterpolatePose(const std::vector<StampedPose>& traj,
                                                 double t,
                                                 double max_gap) {
  if (traj.empty()) return std::nullopt;
  auto it = std::lower_bound(traj.begin(), traj.end(), t,
                             [](const StampedPose& p, double v) { return p.timestamp < v; });
  if (it == traj.begin()) {
    if (it->timestamp - t > max_gap) return std::nullopt;
    return it->pose;
  }
  if (it == traj.end()) {
    const auto& last = traj.back();
    if (t - last.timestamp > max_gap) return std::nullopt;
    return last.pose;
  }
  const StampedPose& b = *it;
  const StampedPose& a = *(it - 1);
  if (t - a.timestamp > max_gap && b.timestamp - t > max_gap) return std::nullopt;
  const double span = b.timestamp - a.timestamp;
  const double s = span > 0 ? (t - a.timestamp) / span : 0.0;
  Eigen::Quaterniond qa(a.pose.linear()), qb(b.pose.linear());
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = qa.slerp(s, qb).toRotationMatrix();
  out.translation() = (1 - s) * a.pose.translation() + s * b.pose.translation();
  return out;
}

Result<Capture> Capture::Open(const std::string& dir, const CaptureOptions& options) {
  if (options.max_association_dt <= 0) {
    return InvalidArgumentError("max_association_dt must be > 0 s (TUM uses 0.02)");
  }
  if (options.frame_stride < 1) return InvalidArgumentError("frame_stride must be >= 1");
  std::error_code ec;
  fs::path root(dir);
  if (!fs::is_directory(root, ec)) {
    return NotFoundError(
        dir + ": not a folder; give a TUM/simulator capture folder or a folder of .pcd files");
  }
  Capture cap;
  cap.dir_ = fs::absolute(root, ec).string();
  const bool has_lists = fs::exists(root / "rgb.txt") || fs::exists(root / "depth.txt");
  std::vector<FrameInfo> frames;
  if (has_lists) {
    cap.kind_ = fs::exists(root / "odometry.txt") ? CaptureKind::kSimulator : CaptureKind::kTum;
    cap.intrinsics_ = TumDefaultIntrinsics(options.tum_camera);
    {
      // Say which default was taken: the wrong freiburg camera is a silent cm-level error.
      static const char* const kNames[] = {"TUM freiburg1 default", "TUM freiburg2 default",
                                           "TUM freiburg3 default",
                                           "Kinect default (525/525/319.5/239.5)"};
      cap.intrinsics_source_ = kNames[static_cast<int>(options.tum_camera)];
    }
    if (fs::exists(root / "camera.json")) {
      SOMKB_RETURN_IF_ERROR(
          ReadIntrinsicsJson(root / "camera.json", cap.intrinsics_, cap.depth_scale_));
      cap.intrinsics_source_ = "camera.json";
    } else if (fs::exists(root / "camera.yaml")) {
      SOMKB_RETURN_IF_ERROR(
          ReadIntrinsicsYaml(root / "camera.yaml", cap.intrinsics_, cap.depth_scale_));
      cap.intrinsics_source_ = "camera.yaml";
    }
    SOMKB_ASSIGN_OR_RETURN(auto rgb, ReadFileList(root / "rgb.txt"));
    SOMKB_ASSIGN_OR_RETURN(auto depth, ReadFileList(root / "depth.txt"));
    if (rgb.empty() || depth.empty()) {
      return CorruptionError((root / (rgb.empty() ? "rgb.txt" : "depth.txt")).string() +
                             ": lists no frames; the capture is empty");
    }
    // Greedy one-to-one association by smallest |dt| (as TUM's associate.py).
    struct Cand {
      double dt;
      std::size_t r, d;
    };
    std::vector<Cand> cands;
    for (std::size_t r = 0; r < rgb.size(); ++r) {
      auto it = std::lower_bound(depth.begin(), depth.end(), rgb[r].timestamp,
                                 [](const ListEntry& e, double v) { return e.timestamp < v; });
      for (auto jt : {it - (it != depth.begin() ? 1 : 0), it}) {
        if (jt == depth.end()) continue;
        double dt = std::abs(jt->timestamp - rgb[r].timestamp);
        if (dt <= options.max_association_dt) {
          cands.push_back({dt, r, static_cast<std::size_t>(jt - depth.begin())});
        }
      }
    }
    std::sort(cands.begin(), cands.end(), [](const Cand& a, const Cand& b) { return a.dt < b.dt; });
    std::vector<long> depth_of(rgb.size(), -1);
    std::vector<bool> depth_used(depth.size(), false);
    for (const auto& c : cands) {
      if (depth_of[c.r] >= 0 || depth_used[c.d]) continue;
      depth_of[c.r] = static_cast<long>(c.d);
      depth_used[c.d] = true;
    }
    for (std::size_t r = 0; r < rgb.size(); ++r) {
      if (depth_of[r] < 0) continue;
      FrameInfo f;
      f.timestamp = rgb[r].timestamp;
      f.rgb_path = rgb[r].path;
      f.depth_path = depth[static_cast<std::size_t>(depth_of[r])].path;
      frames.push_back(std::move(f));
    }
    if (frames.empty()) {
      char buf[160];
      std::snprintf(
          buf, sizeof(buf),
          "no rgb frame has a depth frame within %.0f ms (rgb %.3f..%.3f s, depth %.3f..%.3f s)",
          options.max_association_dt * 1000, rgb.front().timestamp, rgb.back().timestamp,
          depth.front().timestamp, depth.back().timestamp);
      return CorruptionError((root / "rgb.txt").string() + " and depth.txt: " + buf +
                             "; check that the lists belong to the same recording");
    }
    if (fs::exists(root / "groundtruth.txt")) {
      SOMKB_ASSIGN_OR_RETURN(auto gt, ReadTumTrajectory((root / "groundtruth.txt").string()));
      for (auto& f : frames) f.truth = InterpolatePose(gt, f.timestamp, options.max_association_dt);
    }
    if (fs::exists(root / "odometry.txt")) {
      SOMKB_ASSIGN_OR_RETURN(auto odo, ReadTumTrajectory((root / "odometry.txt").string()));
      for (auto& f : frames)
        f.pose_guess = InterpolatePose(odo, f.timestamp, options.max_association_dt);
    }
  } else {
    cap.kind_ = CaptureKind::kPcdFolder;
    cap.intrinsics_ = TumDefaultIntrinsics(TumCamera::kRosDefault);
    cap.intrinsics_source_ = "Kinect default (525/525/319.5/239.5)";
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(root, ec)) {
      if (e.is_regular_file() && e.path().extension() == ".pcd") files.push_back(e.path());
    }
    std::sort(files.begin(), files.end());
    if (files.empty()) {
      return NotFoundError(dir + ": no rgb.txt/depth.txt and no .pcd files; not a capture folder");
    }
    for (std::size_t i = 0; i < files.size(); ++i) {
      FrameInfo f;
      f.depth_path = fs::absolute(files[i], ec).string();
      f.timestamp = TimeFromName(files[i].stem().string()).value_or(static_cast<double>(i));
      auto vp = ReadPcdViewpoint(files[i]);
      if (!vp.ok()) return vp.status();
      f.pose_guess = *vp;
      frames.push_back(std::move(f));
    }
  }
  for (std::size_t i = 0; i < frames.size(); i += static_cast<std::size_t>(options.frame_stride)) {
    if (options.max_frames > 0 &&
        cap.frames_.size() >= static_cast<std::size_t>(options.max_frames))
      break;
    cap.frames_.push_back(frames[i]);
  }
  return cap;
}

Result<View> LoadRgbdFrame(const FrameInfo& info, const CameraIntrinsics& k, double depth_scale) {
  if (!(depth_scale > 0))
    return InvalidArgumentError("depth scale must be > 0 (TUM: 5000 units per metre)");
  std::error_code ec;
  if (!fs::exists(info.depth_path, ec)) {
    return NotFoundError(info.depth_path + ": depth image missing; restore it or pass --skip-bad");
  }
  cv::Mat depth;
  try {
    depth = cv::imread(info.depth_path, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    depth.release();
  }
  if (depth.empty()) {
    return CorruptionError(info.depth_path +
                           ": cannot decode the depth PNG (truncated or corrupt); "
                           "re-export the frame or pass --skip-bad");
  }
  if (depth.type() != CV_16UC1) {
    return CorruptionError(info.depth_path +
                           ": depth must be a 16-bit single-channel PNG (TUM format)");
  }
  View v;
  v.info = info;
  v.width = depth.cols;
  v.height = depth.rows;
  if (!info.rgb_path.empty()) {
    if (!fs::exists(info.rgb_path, ec)) {
      return NotFoundError(info.rgb_path + ": colour image missing; restore it or pass --skip-bad");
    }
    cv::Mat bgr;
    try {
      bgr = cv::imread(info.rgb_path, cv::IMREAD_COLOR);
    } catch (const cv::Exception& e) {
      bgr.release();
    }
    if (bgr.empty()) {
      return CorruptionError(info.rgb_path +
                             ": cannot decode the colour PNG (truncated or corrupt); "
                             "re-export the frame or pass --skip-bad");
    }
    if (bgr.cols != depth.cols || bgr.rows != depth.rows) {
      return CorruptionError(info.rgb_path + ": colour is " + std::to_string(bgr.cols) + "x" +
                             std::to_string(bgr.rows) + " but depth is " +
                             std::to_string(depth.cols) + "x" + std::to_string(depth.rows) +
                             "; both must be registered at one size");
    }
    cv::Mat gray;
    cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
    v.gray.assign(gray.datastart, gray.dataend);
    v.colors.resize(static_cast<std::size_t>(depth.cols) * depth.rows);
    for (int r = 0; r < bgr.rows; ++r) {
      const auto* row = bgr.ptr<cv::Vec3b>(r);
      for (int c = 0; c < bgr.cols; ++c) {
        v.colors[static_cast<std::size_t>(r) * bgr.cols + c] = {row[c][2], row[c][1], row[c][0]};
      }
    }
  }
  // Intrinsics are for k.width x k.height; scale them if the images differ.
  const double sx = static_cast<double>(depth.cols) / k.width;
  const double sy = static_cast<double>(depth.rows) / k.height;
  const double fx = k.fx * sx, fy = k.fy * sy, cx = k.cx * sx, cy = k.cy * sy;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  v.points.resize(static_cast<std::size_t>(depth.cols) * depth.rows);
  for (int r = 0; r < depth.rows; ++r) {
    const auto* row = depth.ptr<std::uint16_t>(r);
    for (int c = 0; c < depth.cols; ++c) {
      auto& p = v.points[static_cast<std::size_t>(r) * depth.cols + c];
      if (row[c] == 0) {
        p = Eigen::Vector3f(nan, nan, nan);
        continue;
      }
      const double z = row[c] / depth_scale;
      p = Eigen::Vector3f(static_cast<float>((c - cx) * z / fx),
                          static_cast<float>((r - cy) * z / fy), static_cast<float>(z));
    }
  }
  return v;
}

Result<View> Capture::LoadView(std::size_t i) const {
  if (i >= frames_.size()) return InvalidArgumentError("view index out of range");
  if (kind_ == CaptureKind::kPcdFolder) {
    SOMKB_ASSIGN_OR_RETURN(View v, LoadPcdView(frames_[i].depth_path));
    v.info = frames_[i];
    return v;
  }
  return LoadRgbdFrame(frames_[i], intrinsics_, depth_scale_);
}

}  // namespace somkb::mapping
