// SPDX-License-Identifier: BSD-3-Clause
//
// The capture writer: camera paths with odometry, the TUM RGB-D folder,
// truth.json and the opening episodes. OpenCV is used only to encode PNGs
// (imgcodecs, fixed compression level, so the bytes are reproducible).
#include "somkb/sim/simulator.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <system_error>
#include <thread>
#include <vector>

#include "sim/random.h"

namespace somkb::sim {
namespace {

namespace fs = std::filesystem;
using Eigen::Vector3d;
using nlohmann::ordered_json;

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
constexpr double kStartStamp = 1000.0;
constexpr double kDepthScale = 5000.0;

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

std::string Stamp(double t) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.6f", t);
  return buf;
}

ordered_json Vec(const Vector3d& v) { return ordered_json::array({v.x(), v.y(), v.z()}); }

Eigen::Quaterniond Quat(const Eigen::Isometry3d& pose) {
  Eigen::Quaterniond q(pose.rotation());
  q.normalize();
  if (q.w() < 0) q.coeffs() *= -1.0;
  return q;
}

ordered_json PoseJson(const Eigen::Isometry3d& pose) {
  Eigen::Quaterniond q = Quat(pose);
  return ordered_json{{"position", Vec(pose.translation())},
                      {"orientation", ordered_json::array({q.x(), q.y(), q.z(), q.w()})}};
}

// Turns about world z through `centre`.
Eigen::Isometry3d YawAbout(const Vector3d& centre, double yaw) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t = Eigen::Translation3d(centre) * Eigen::AngleAxisd(yaw, Vector3d::UnitZ()) *
      Eigen::Translation3d(-centre);
  return t;
}

// The camera (optical frame) of a head at `head` turned by yaw and pitched
// down by `tilt`; the Kinect sits `offset` metres in front of the tilt axis.
Eigen::Isometry3d HeadCamera(const Vector3d& head, double yaw, double tilt, double offset) {
  const Vector3d forward(std::cos(yaw) * std::cos(tilt), std::sin(yaw) * std::cos(tilt),
                         -std::sin(tilt));
  const Vector3d eye = head + offset * forward;
  return LookAt(eye, eye + forward);
}

std::vector<CapturePose> SweepPath(const Kitchen& k,
                                   const SimulatorOptions& o,
                                   internal::Rng& rng) {
  std::vector<CapturePose> path;
  const int frames = o.frames;
  const int bases = std::clamp(frames / 8, 1, 3);
  double stamp = kStartStamp;
  for (int b = 0; b < bases; ++b) {
    const int n = frames / bases + (b < frames % bases ? 1 : 0);
    const double x = k.run_begin_x + (k.run_end_x - k.run_begin_x) * (b + 0.5) / bases +
                     rng.Uniform(-0.05, 0.05);
    const double y = std::min(k.front_y + 1.05 + rng.Uniform(-0.05, 0.05), k.room_size.y() - 0.4);
    const Vector3d head(x, y, 1.40);
    const double base_yaw = -0.5 * kPi + rng.Uniform(-0.05, 0.05);
    const int rows = n >= 4 ? 2 : 1;
    const int per_row = (n + rows - 1) / rows;
    for (int i = 0; i < n; ++i) {
      const int row = i / per_row, col = i % per_row;
      const int count = std::min(per_row, n - row * per_row);
      double s = count > 1 ? static_cast<double>(col) / (count - 1) : 0.5;
      if (row % 2 == 1) s = 1.0 - s;  // serpentine, so consecutive views overlap
      const double pan = (40.0 - 80.0 * s) * kDeg;
      const double tilt = (rows == 1 ? 20.0 : (row == 0 ? -10.0 : 35.0)) * kDeg;
      CapturePose p;
      p.stamp = stamp;
      p.camera_in_world = HeadCamera(head, base_yaw + pan, tilt, 0.10);
      path.push_back(p);
      stamp += 0.5;
    }
    stamp += 5.0;  // the base drives to the next pose
  }
  return path;
}

std::vector<CapturePose> HandheldPath(const Kitchen& k,
                                      const SimulatorOptions& o,
                                      internal::Rng& rng) {
  std::vector<CapturePose> path;
  double phase[6];
  for (double& p : phase) p = rng.Uniform(0.0, 2.0 * kPi);
  const double a = k.run_begin_x + 0.25, b = k.run_end_x - 0.25;
  for (int i = 0; i < o.frames; ++i) {
    const double s = o.frames > 1 ? static_cast<double>(i) / (o.frames - 1) : 0.5;
    const double x = a + (b - a) * s;
    const double y =
        std::min(k.front_y + 1.0 + 0.12 * std::sin(2 * kPi * s + phase[0]), k.room_size.y() - 0.4);
    const double z = 1.50 + 0.04 * std::sin(6 * kPi * s + phase[1]);
    const Vector3d target(x + 0.25 * std::sin(1.4 * kPi * s + phase[2]), 0.25,
                          0.95 + 0.45 * std::sin(kPi * s + phase[3]));
    Eigen::Isometry3d cam = LookAt(Vector3d(x, y, z), target);
    const double roll = 3.0 * kDeg * std::sin(2.6 * kPi * s + phase[4]);
    cam.linear() = cam.linear() * Eigen::AngleAxisd(roll, Vector3d::UnitZ()).toRotationMatrix();
    CapturePose p;
    p.stamp = kStartStamp + 0.1 * i;
    p.camera_in_world = cam;
    path.push_back(p);
  }
  return path;
}

// Wheel-odometry-like guess: drift that grows with the distance travelled,
// reaching odom_drift metres and odom_drift_deg of yaw at the end, plus a
// random walk of per-frame noise. The first view is exact.
void AddOdometry(const SimulatorOptions& o, internal::Rng& rng, std::vector<CapturePose>* path) {
  if (path->empty()) return;
  std::vector<double> travelled(path->size(), 0.0);
  for (size_t i = 1; i < path->size(); ++i) {
    const auto& p0 = (*path)[i - 1].camera_in_world;
    const auto& p1 = (*path)[i].camera_in_world;
    const double angle = Eigen::AngleAxisd(p0.rotation().transpose() * p1.rotation()).angle();
    travelled[i] = travelled[i - 1] + (p1.translation() - p0.translation()).norm() + 0.1 * angle;
  }
  const double total = std::max(travelled.back(), 1e-9);
  const double heading = rng.Uniform(0.0, 2.0 * kPi);
  const Vector3d drift_dir(std::cos(heading), std::sin(heading), 0.0);
  const double yaw_sign = rng.Chance(0.5) ? 1.0 : -1.0;
  const Vector3d centre = path->front().camera_in_world.translation();
  Vector3d walk = Vector3d::Zero();
  double walk_yaw = 0.0;
  for (size_t i = 0; i < path->size(); ++i) {
    if (i > 0) {
      walk += o.odom_noise * Vector3d(rng.Gauss(), rng.Gauss(), 0.0);
      walk_yaw += o.odom_noise_deg * kDeg * rng.Gauss();
    }
    const double s = travelled[i] / total;
    const Eigen::Isometry3d error =
        Eigen::Translation3d(o.odom_drift * s * drift_dir + walk) *
        YawAbout(centre, yaw_sign * o.odom_drift_deg * kDeg * s + walk_yaw);
    (*path)[i].odometry = error * (*path)[i].camera_in_world;
  }
}

Status WriteFile(const fs::path& file, const std::string& bytes, uint64_t* total) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  if (!out)
    return IOError("cannot create " + file.string() + "; check that the folder is writable");
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out.close();
  if (!out)
    return IOError("writing " + file.string() + " failed (disk full?); free space and run again");
  *total += bytes.size();
  return Status::Ok();
}

// Encodes a frame's colour and depth PNGs.
Status EncodeFrame(const RenderedFrame& f,
                   int compression,
                   std::string* rgb_png,
                   std::string* depth_png) {
  try {
    cv::Mat bgr(f.height, f.width, CV_8UC3);
    cv::Mat depth(f.height, f.width, CV_16UC1);
    for (int v = 0; v < f.height; ++v) {
      auto* row = bgr.ptr<uint8_t>(v);
      auto* drow = depth.ptr<uint16_t>(v);
      for (int u = 0; u < f.width; ++u) {
        const size_t idx = static_cast<size_t>(v) * f.width + u;
        row[3 * u + 0] = f.rgb[3 * idx + 2];
        row[3 * u + 1] = f.rgb[3 * idx + 1];
        row[3 * u + 2] = f.rgb[3 * idx + 0];
        const double d = std::round(f.depth[idx] * kDepthScale);
        drow[u] = static_cast<uint16_t>(std::clamp(d, 0.0, 65535.0));
      }
    }
    const std::vector<int> params = {cv::IMWRITE_PNG_COMPRESSION, compression,
                                     cv::IMWRITE_PNG_STRATEGY, cv::IMWRITE_PNG_STRATEGY_DEFAULT};
    // The two images are encoded side by side (zlib is the slow part).
    std::vector<uint8_t> rgb_buf, depth_buf;
    bool depth_ok = false;
    std::string depth_error;
    std::thread depth_thread([&]() {
      try {
        depth_ok = cv::imencode(".png", depth, depth_buf, params);
      } catch (const cv::Exception& e) {
        depth_error = e.what();
      }
    });
    bool rgb_ok = false;
    std::string rgb_error;
    try {
      rgb_ok = cv::imencode(".png", bgr, rgb_buf, params);
    } catch (const cv::Exception& e) {
      rgb_error = e.what();
    }
    depth_thread.join();
    if (!rgb_ok) return InternalError("PNG encoding of a colour frame failed " + rgb_error);
    if (!depth_ok) return InternalError("PNG encoding of a depth frame failed " + depth_error);
    rgb_png->assign(rgb_buf.begin(), rgb_buf.end());
    depth_png->assign(depth_buf.begin(), depth_buf.end());
  } catch (const std::exception& e) {  // cv::Exception, std::system_error from std::thread
    return InternalError(std::string("PNG encoder: ") + e.what());
  }
  return Status::Ok();
}

std::string TumHeader(const std::string& what, const SimulatorOptions& o) {
  return "# " + what + "\n# generated by somkb simulate --seed " + std::to_string(o.kitchen.seed) +
         "\n# timestamp " +
         (what.find("trajectory") != std::string::npos ? "tx ty tz qx qy qz qw" : "filename") +
         "\n";
}

// Writes a sequence of frames as a TUM folder (rgb/, depth/, lists and
// groundtruth) under `dir`.
struct SequenceWriter {
  fs::path dir;
  const SimulatorOptions* options;
  std::string rgb_list, depth_list, truth, odometry;
  uint64_t bytes = 0;
  uint64_t frame_bytes = 0;

  Status Begin() {
    std::error_code ec;
    fs::create_directories(dir / "rgb", ec);
    if (!ec) fs::create_directories(dir / "depth", ec);
    if (ec) return IOError("cannot create " + (dir / "rgb").string() + ": " + ec.message());
    rgb_list = TumHeader("color images", *options);
    depth_list = TumHeader("depth maps (16-bit PNG, metres * 5000, 0 = no reading)", *options);
    truth = TumHeader("ground truth trajectory (camera optical frame in world)", *options);
    odometry = TumHeader("odometry trajectory (the robot's pose guess, with drift)", *options);
    return Status::Ok();
  }
  Status Add(const RenderedFrame& f, const CapturePose& pose) {
    std::string rgb_png, depth_png;
    SOMKB_RETURN_IF_ERROR(EncodeFrame(f, options->png_compression, &rgb_png, &depth_png));
    const std::string name = Stamp(pose.stamp) + ".png";
    const uint64_t before = bytes;
    SOMKB_RETURN_IF_ERROR(WriteFile(dir / "rgb" / name, rgb_png, &bytes));
    SOMKB_RETURN_IF_ERROR(WriteFile(dir / "depth" / name, depth_png, &bytes));
    frame_bytes += bytes - before;
    rgb_list += Stamp(pose.stamp) + " rgb/" + name + "\n";
    depth_list += Stamp(pose.stamp) + " depth/" + name + "\n";
    truth += TumLine(pose.stamp, pose.camera_in_world) + "\n";
    odometry += TumLine(pose.stamp, pose.odometry) + "\n";
    return Status::Ok();
  }
  Status Finish(bool with_odometry) {
    SOMKB_RETURN_IF_ERROR(WriteFile(dir / "rgb.txt", rgb_list, &bytes));
    SOMKB_RETURN_IF_ERROR(WriteFile(dir / "depth.txt", depth_list, &bytes));
    SOMKB_RETURN_IF_ERROR(WriteFile(dir / "groundtruth.txt", truth, &bytes));
    if (with_odometry) SOMKB_RETURN_IF_ERROR(WriteFile(dir / "odometry.txt", odometry, &bytes));
    return Status::Ok();
  }
};

std::string CameraJson(const CameraIntrinsics& in) {
  ordered_json j{{"fx", in.fx},       {"fy", in.fy},         {"cx", in.cx},        {"cy", in.cy},
                 {"width", in.width}, {"height", in.height}, {"depth_scale", 5000}};
  return j.dump(2) + "\n";
}

// Openable parts for episodes: a drawer and a door first when there are
// both, then a seeded choice of the rest.
std::vector<int> ChooseEpisodes(const Kitchen& k, int count, internal::Rng& rng) {
  std::vector<int> joints;
  for (size_t j = 0; j < k.joints.size(); ++j)
    if (k.joints[j].type != JointType::kFixed) joints.push_back(static_cast<int>(j));
  for (int i = static_cast<int>(joints.size()) - 1; i > 0; --i)
    std::swap(joints[i], joints[rng.Index(i + 1)]);
  // Bring the first drawer to the front, then the first door after it.
  size_t next = 0;
  for (JointType type : {JointType::kPrismatic, JointType::kRevolute}) {
    auto it = std::find_if(joints.begin() + next, joints.end(),
                           [&](int x) { return k.joints[x].type == type; });
    if (it == joints.end()) continue;
    std::rotate(joints.begin() + next, it, it + 1);
    ++next;
  }
  if (static_cast<int>(joints.size()) > count) joints.resize(count);
  return joints;
}

Status WriteEpisode(const Kitchen& k,
                    int joint_index,
                    const SimulatorOptions& o,
                    int episode,
                    internal::Rng& rng,
                    const fs::path& root,
                    CaptureSummary* summary,
                    uint64_t* rays) {
  const Joint& joint = k.joints[joint_index];
  const KitchenObject& part = k.objects[joint.child];
  int handle = -1;
  for (const Handle& h : k.handles)
    if (h.attached_to == joint.child) handle = h.object;
  const double q_open = joint.upper * (joint.type == JointType::kRevolute ? 0.9 : 0.85);

  // One viewpoint in front of the part, beside the hinge so the opened door
  // shows its inner face, higher for drawers and bottom-hinged doors.
  const Vector3d c = part.pose.translation();
  Vector3d eye = c + Vector3d(0.0, 1.3, 0.0);
  if (joint.type == JointType::kRevolute && std::fabs(joint.axis.z()) > 0.9) {
    eye.x() += (c.x() >= joint.origin.x() ? 0.35 : -0.35);
    eye.z() = std::clamp(c.z() + 0.2, 1.1, 1.7);
  } else {
    eye.z() = std::clamp(c.z() + 0.7, 1.2, 1.7);
  }
  eye.y() = std::min(eye.y(), k.room_size.y() - 0.3);
  const Eigen::Isometry3d camera = LookAt(eye, c + Vector3d(0.0, 0.2, 0.0));

  SequenceWriter w;
  w.dir = root / "interactions" / part.id;
  w.options = &o;
  SOMKB_RETURN_IF_ERROR(w.Begin());
  const double t0 = kStartStamp + 10000.0 * (episode + 1);
  const double duration = 3.0;
  for (int state = 0; state < 2; ++state) {
    std::vector<double> q(k.joints.size(), 0.0);
    if (state == 1) q[joint_index] = q_open;
    SOMKB_ASSIGN_OR_RETURN(auto renderer, SceneRenderer::Create(k.Posed(q), k.light));
    RenderedFrame f =
        renderer->Render(camera, o.intrinsics, o.noise,
                         internal::Hash(o.kitchen.seed, 0xE915, episode, state), o.threads);
    *rays += f.rays;
    CapturePose p;
    p.stamp = state == 0 ? t0 : t0 + duration + 2.0;
    p.camera_in_world = camera;
    p.odometry = camera;
    SOMKB_RETURN_IF_ERROR(w.Add(f, p));
  }
  SOMKB_RETURN_IF_ERROR(w.Finish(false));

  // The handle's path while opening: minimum-jerk profile, 10 Hz, noisy.
  std::string noisy = TumHeader("handle trajectory while opening (noisy, 10 Hz)", o);
  std::string exact = TumHeader("handle trajectory while opening (exact, 10 Hz)", o);
  const int samples = static_cast<int>(std::lround(duration * 10.0)) + 1;
  for (int i = 0; i < samples && handle >= 0; ++i) {
    const double tau = static_cast<double>(i) / (samples - 1);
    const double profile = tau * tau * tau * (10.0 - 15.0 * tau + 6.0 * tau * tau);
    std::vector<double> q(k.joints.size(), 0.0);
    q[joint_index] = q_open * profile;
    const Eigen::Isometry3d pose = k.ObjectPose(handle, q);
    const double t = t0 + 1.0 + 0.1 * i;
    exact += TumLine(t, pose) + "\n";
    Eigen::Isometry3d n = pose;
    n.translation() += o.trajectory_noise * Vector3d(rng.Gauss(), rng.Gauss(), rng.Gauss());
    const Vector3d axis = Vector3d(rng.Gauss(), rng.Gauss(), rng.Gauss()).normalized();
    n.linear() = Eigen::AngleAxisd(0.5 * kDeg * rng.Gauss(), axis).toRotationMatrix() * n.linear();
    noisy += TumLine(t, n) + "\n";
  }
  SOMKB_RETURN_IF_ERROR(WriteFile(w.dir / "handle_trajectory.txt", noisy, &w.bytes));
  SOMKB_RETURN_IF_ERROR(WriteFile(w.dir / "handle_trajectory_truth.txt", exact, &w.bytes));

  ordered_json e{
      {"object", part.id},
      {"class", part.klass},
      {"joint", joint.id},
      {"type", JointTypeName(joint.type)},
      {"axis", Vec(joint.axis)},
      {"origin", Vec(joint.origin)},
      {"limits", {{"lower", joint.lower}, {"upper", joint.upper}}},
      {"handle", handle >= 0 ? ordered_json(k.objects[handle].id) : ordered_json(nullptr)},
      {"q_closed", 0.0},
      {"q_opened", q_open},
      {"closed_stamp", Stamp(t0)},
      {"opened_stamp", Stamp(t0 + duration + 2.0)},
      {"trajectory_rate_hz", 10},
      {"trajectory_noise_m", o.trajectory_noise},
      {"camera", PoseJson(camera)}};
  SOMKB_RETURN_IF_ERROR(WriteFile(w.dir / "episode.json", e.dump(2) + "\n", &w.bytes));
  summary->bytes += w.bytes;
  summary->interaction_ids.push_back(part.id);
  return Status::Ok();
}

const char* const kCaptureEntries[] = {"rgb",          "depth",       "interactions",
                                       "rgb.txt",      "depth.txt",   "groundtruth.txt",
                                       "odometry.txt", "camera.json", "truth.json"};

}  // namespace

std::string TumLine(double stamp, const Eigen::Isometry3d& pose) {
  const Eigen::Quaterniond q = Quat(pose);
  const Vector3d t = pose.translation();
  char buf[256];
  std::snprintf(buf, sizeof(buf), "%.6f %.6f %.6f %.6f %.6f %.6f %.6f %.6f", stamp, t.x(), t.y(),
                t.z(), q.x(), q.y(), q.z(), q.w());
  return buf;
}

std::string TruthJson(const Kitchen& k) {
  auto name = [&](int i) { return i >= 0 ? ordered_json(k.objects[i].id) : ordered_json(nullptr); };
  ordered_json objects = ordered_json::array();
  for (const KitchenObject& o : k.objects) {
    ordered_json parts = ordered_json::array();
    for (int p : o.parts) parts.push_back(k.objects[p].id);
    objects.push_back(
        {{"id", o.id},
         {"class", o.klass},
         {"pose", PoseJson(o.pose)},
         {"dimensions", Vec(o.dimensions)},
         {"parent", name(o.parent)},
         {"parts", parts},
         {"joint", o.joint >= 0 ? ordered_json(k.joints[o.joint].id) : ordered_json(nullptr)}});
  }
  ordered_json joints = ordered_json::array();
  for (const Joint& j : k.joints) {
    const char* klass = j.type == JointType::kRevolute    ? "HingedJoint"
                        : j.type == JointType::kPrismatic ? "PrismaticJoint"
                                                          : "FixedJoint";
    joints.push_back({{"id", j.id},
                      {"class", klass},
                      {"type", JointTypeName(j.type)},
                      {"parent", name(j.parent)},
                      {"child", name(j.child)},
                      {"axis", Vec(j.axis)},
                      {"origin", Vec(j.origin)},
                      {"limits", {{"lower", j.lower}, {"upper", j.upper}}}});
  }
  ordered_json handles = ordered_json::array();
  for (const Handle& h : k.handles) {
    const KitchenObject& o = k.objects[h.object];
    handles.push_back({{"id", o.id},
                       {"class", "Handle"},
                       {"kind", h.kind == HandleKind::kBar ? "bar" : "knob"},
                       {"orientation", h.vertical ? "vertical" : "horizontal"},
                       {"attached_to", name(h.attached_to)},
                       {"pose", PoseJson(o.pose)},
                       {"size", Vec(o.dimensions)},
                       {"specular", h.specular}});
  }
  ordered_json doc{
      {"format", "somkb-sim-truth/1"},
      {"namespace", "http://knowrob.org/kb/knowrob.owl#"},
      {"frame", "world: x along the back wall, y into the room, z up; metres, quaternions x y z w"},
      {"seed", k.options.seed},
      {"room", {{"size", Vec(k.room_size)}, {"light", Vec(k.light)}}},
      {"objects", objects},
      {"joints", joints},
      {"handles", handles}};
  return doc.dump(2) + "\n";
}

Status SimulatorOptions::Validate() const {
  SOMKB_RETURN_IF_ERROR(kitchen.Validate());
  SOMKB_RETURN_IF_ERROR(intrinsics.Validate());
  SOMKB_RETURN_IF_ERROR(noise.Validate());
  if (frames < 1 || frames > 100000) {
    return InvalidArgumentError("frames = " + std::to_string(frames) + ": pass --frames 1..100000");
  }
  if (!(odom_drift >= 0) || !(odom_drift_deg >= 0) || !(odom_noise >= 0) ||
      !(odom_noise_deg >= 0) ||
      !std::isfinite(odom_drift + odom_drift_deg + odom_noise + odom_noise_deg)) {
    return InvalidArgumentError(
        "odometry drift and noise must be >= 0; pass "
        "--odom-drift/--odom-drift-deg/--odom-noise/--odom-noise-deg >= 0");
  }
  if (interactions < 0) {
    return InvalidArgumentError("interactions = " + std::to_string(interactions) +
                                " is negative; pass --interactions 0..");
  }
  if (!(trajectory_noise >= 0)) {
    return InvalidArgumentError(
        "trajectory_noise must be >= 0 metres; pass --trajectory-noise >= 0");
  }
  if (threads < 1 || threads > 64) {
    return InvalidArgumentError("threads = " + std::to_string(threads) + ": pass --threads 1..64");
  }
  if (png_compression < 0 || png_compression > 9) {
    return InvalidArgumentError("png_compression = " + std::to_string(png_compression) +
                                ": pass 0..9");
  }
  return Status::Ok();
}

Status CheckOutputFolder(const std::string& out, bool overwrite) {
  if (out.empty()) return InvalidArgumentError("no output folder; pass --out DIR");
  std::error_code ec;
  const fs::path dir(out);
  if (fs::exists(dir, ec)) {
    if (!fs::is_directory(dir, ec)) {
      return InvalidArgumentError("output " + out +
                                  " exists and is not a folder; pass --out a new or empty folder");
    }
    if (::access(dir.c_str(), W_OK | X_OK) != 0) {
      return PermissionDeniedError("output folder " + out +
                                   " is not writable; choose another --out");
    }
    if (!fs::is_empty(dir, ec) && !overwrite) {
      return AlreadyExistsError(
          "output folder " + out +
          " is not empty; choose a new folder or pass --overwrite to replace its capture");
    }
    return Status::Ok();
  }
  // The nearest existing ancestor must be a writable folder.
  fs::path parent = fs::absolute(dir, ec).parent_path();
  while (!parent.empty() && !fs::exists(parent, ec)) {
    if (parent == parent.parent_path()) break;
    parent = parent.parent_path();
  }
  if (!fs::is_directory(parent, ec)) {
    return InvalidArgumentError("cannot create output folder " + out + ": " + parent.string() +
                                " is not a folder; pass --out under a writable folder");
  }
  if (::access(parent.c_str(), W_OK | X_OK) != 0) {
    return PermissionDeniedError("cannot create output folder " + out + ": " + parent.string() +
                                 " is not writable; choose another --out");
  }
  return Status::Ok();
}

std::vector<CapturePose> MakeCameraPath(const Kitchen& kitchen, const SimulatorOptions& options) {
  internal::Rng rng(internal::Hash(options.kitchen.seed, 0x9A7E));
  std::vector<CapturePose> path = options.path == CameraPathKind::kSweep
                                      ? SweepPath(kitchen, options, rng)
                                      : HandheldPath(kitchen, options, rng);
  AddOdometry(options, rng, &path);
  return path;
}

Result<CaptureSummary> SimulateCapture(const SimulatorOptions& options) {
  // Everything that can be refused is refused before the first write.
  SOMKB_RETURN_IF_ERROR(options.Validate());
  SOMKB_RETURN_IF_ERROR(CheckOutputFolder(options.out, options.overwrite));
  SOMKB_ASSIGN_OR_RETURN(Kitchen kitchen, GenerateKitchen(options.kitchen));
  SOMKB_ASSIGN_OR_RETURN(auto renderer, SceneRenderer::Create(kitchen.primitives, kitchen.light));
  const std::vector<CapturePose> path = MakeCameraPath(kitchen, options);

  const fs::path root(options.out);
  std::error_code ec;
  fs::create_directories(root, ec);
  if (ec) return IOError("cannot create output folder " + options.out + ": " + ec.message());
  if (options.overwrite) {
    for (const char* entry : kCaptureEntries) {
      fs::remove_all(root / entry, ec);
      if (ec)
        return IOError("cannot remove " + (root / entry).string() +
                       " of the old capture: " + ec.message());
    }
  }

  CaptureSummary summary;
  SequenceWriter w;
  w.dir = root;
  w.options = &options;
  SOMKB_RETURN_IF_ERROR(w.Begin());
  for (size_t i = 0; i < path.size(); ++i) {
    auto t = std::chrono::steady_clock::now();
    RenderedFrame f =
        renderer->Render(path[i].camera_in_world, options.intrinsics, options.noise,
                         internal::Hash(options.kitchen.seed, 0xF4A3E, i), options.threads);
    summary.render_seconds += Seconds(t);
    summary.rays += f.rays;
    t = std::chrono::steady_clock::now();
    SOMKB_RETURN_IF_ERROR(w.Add(f, path[i]));
    summary.write_seconds += Seconds(t);
  }
  SOMKB_RETURN_IF_ERROR(w.Finish(true));
  SOMKB_RETURN_IF_ERROR(WriteFile(root / "camera.json", CameraJson(options.intrinsics), &w.bytes));
  SOMKB_RETURN_IF_ERROR(WriteFile(root / "truth.json", TruthJson(kitchen), &w.bytes));
  summary.frames = static_cast<int>(path.size());
  summary.frame_bytes = w.frame_bytes;
  summary.bytes = w.bytes;

  internal::Rng rng(internal::Hash(options.kitchen.seed, 0xE915));
  const std::vector<int> episodes = ChooseEpisodes(kitchen, options.interactions, rng);
  uint64_t episode_rays = 0;  // not in the sequence's rays-per-second figure
  for (size_t e = 0; e < episodes.size(); ++e) {
    auto t = std::chrono::steady_clock::now();
    SOMKB_RETURN_IF_ERROR(WriteEpisode(kitchen, episodes[e], options, static_cast<int>(e), rng,
                                       root, &summary, &episode_rays));
    summary.write_seconds += Seconds(t);
  }
  summary.interactions = static_cast<int>(episodes.size());
  return summary;
}

}  // namespace somkb::sim
