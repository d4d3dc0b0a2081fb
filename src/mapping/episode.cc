// SPDX-License-Identifier: BSD-3-Clause
//
// Opening episodes: joint learning, temporal difference registration, the
// moving part and its front. Both views come from one viewpoint, so the
// difference is taken in the closed view's depth image (a projection instead
// of a nearest-neighbour search), and the moving points are clustered on a
// voxel grid.
#include "somkb/mapping/episode.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <numeric>
#include <unordered_map>

#include "somkb/mapping/capture.h"
#include "somkb/mapping/preprocess.h"

namespace somkb::mapping {
namespace {

using Eigen::Vector3d;
namespace fs = std::filesystem;

// The closed view as a depth image in its camera frame, for look-ups.
struct DepthImage {
  const View* view = nullptr;
  CameraIntrinsics K;
  Eigen::Isometry3d T_cam_world = Eigen::Isometry3d::Identity();

  // Pixel of a world point, or false when it is behind or outside the image.
  bool Project(const Vector3d& p_world, int* u, int* v, double* z) const {
    const Vector3d c = T_cam_world * p_world;
    if (c.z() <= 0.05) return false;
    *u = static_cast<int>(std::lround(K.fx * c.x() / c.z() + K.cx));
    *v = static_cast<int>(std::lround(K.fy * c.y() / c.z() + K.cy));
    *z = c.z();
    return *u >= 0 && *v >= 0 && *u < view->width && *v < view->height;
  }
  const Eigen::Vector3f& At(int u, int v) const {
    return view->points[static_cast<std::size_t>(v) * view->width + u];
  }
  // Smallest distance (camera frame) from c to the valid pixels within
  // `radius` of (u, v); infinity when all are invalid.
  double NearestWithin(const Vector3d& p_world, int u, int v, int radius) const {
    const Eigen::Vector3f c = (T_cam_world * p_world).cast<float>();
    double best = std::numeric_limits<double>::infinity();
    for (int dv = -radius; dv <= radius; ++dv)
      for (int du = -radius; du <= radius; ++du) {
        const int x = u + du, y = v + dv;
        if (x < 0 || y < 0 || x >= view->width || y >= view->height) continue;
        const Eigen::Vector3f& q = At(x, y);
        if (!q.allFinite()) continue;
        best = std::min(best, static_cast<double>((q - c).norm()));
      }
    return best;
  }
};

// Connected components of points on a grid of `cell` metres (26-neighbours).
std::vector<int> Components(const std::vector<Vector3d>& pts, double cell, int* count) {
  auto key = [cell](const Vector3d& p) {
    const auto ix = static_cast<std::int64_t>(std::floor(p.x() / cell));
    const auto iy = static_cast<std::int64_t>(std::floor(p.y() / cell));
    const auto iz = static_cast<std::int64_t>(std::floor(p.z() / cell));
    return std::array<std::int64_t, 3>{ix, iy, iz};
  };
  auto hash = [](const std::array<std::int64_t, 3>& k) {
    return static_cast<std::uint64_t>(k[0] * 73856093LL) ^
           static_cast<std::uint64_t>(k[1] * 19349663LL) ^
           static_cast<std::uint64_t>(k[2] * 83492791LL);
  };
  struct Hash {
    decltype(hash) h;
    std::size_t operator()(const std::array<std::int64_t, 3>& k) const { return h(k); }
  };
  std::unordered_map<std::array<std::int64_t, 3>, int, Hash> cells(16, Hash{hash});
  std::vector<int> cell_of(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) {
    auto [it, inserted] = cells.try_emplace(key(pts[i]), static_cast<int>(cells.size()));
    cell_of[i] = it->second;
  }
  std::vector<int> parent(cells.size());
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (const auto& [k, id] : cells)
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          auto it = cells.find({k[0] + dx, k[1] + dy, k[2] + dz});
          if (it != cells.end()) parent[find(id)] = find(it->second);
        }
  std::unordered_map<int, int> label;
  std::vector<int> out(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) {
    auto [it, inserted] = label.try_emplace(find(cell_of[i]), static_cast<int>(label.size()));
    out[i] = it->second;
  }
  *count = static_cast<int>(label.size());
  return out;
}

double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  const std::size_t k = std::min(
      v.size() - 1, static_cast<std::size_t>(std::lround(p * static_cast<double>(v.size() - 1))));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

// The part's motion from closed (q = 0) to the last configuration.
Eigen::Isometry3d Motion(const ArticulationModel& m) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  if (m.type == JointModelType::kPrismatic) t.translation() = m.upper * m.axis;
  if (m.type == JointModelType::kRevolute) {
    t.linear() = Eigen::AngleAxisd(m.upper, m.axis).toRotationMatrix();
    t.translation() = m.origin - t.linear() * m.origin;
  }
  return t;
}

}  // namespace

Status EpisodeOptions::Validate() const {
  if (!(moved_distance_m > 0.0))
    return InvalidArgumentError("episode: moved_distance_m must be positive (SOM+ uses 0.005)");
  if (!(back_projection_m > 0.0))
    return InvalidArgumentError("episode: back_projection_m must be positive");
  if (!(cluster_distance_m > 0.0))
    return InvalidArgumentError("episode: cluster_distance_m must be positive");
  if (pixel_stride < 1) return InvalidArgumentError("episode: pixel_stride must be at least 1");
  return articulation.Validate();
}

Eigen::Isometry3d MeasuredFront::T_map_front() const {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear().col(0) = width_axis;
  t.linear().col(1) = normal;
  t.linear().col(2) = height_axis;
  t.translation() = centre;
  return t;
}

Result<EpisodeResult> ProcessEpisode(const std::string& dir, const EpisodeOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  SOMKB_RETURN_IF_ERROR(options.Validate());
  EpisodeResult out;
  out.dir = dir;
  out.part_id = fs::path(dir).lexically_normal().filename().string();
  if (out.part_id.empty())
    out.part_id = fs::path(dir).lexically_normal().parent_path().filename().string();

  // 1. The joint, from the handle's trajectory (map frame).
  const std::string traj_path = (fs::path(dir) / "handle_trajectory.txt").string();
  SOMKB_ASSIGN_OR_RETURN(out.trajectory, ReadTumTrajectory(traj_path));
  Result<ArticulationModel> joint =
      LearnArticulation(SamplesFromPoses(out.trajectory), options.articulation);
  if (!joint.ok())
    return Status(joint.status().code(), traj_path + ": " + joint.status().message());
  out.joint = std::move(*joint);

  // 2. The two views and their camera poses.
  SOMKB_ASSIGN_OR_RETURN(Capture capture, Capture::Open(dir));
  if (capture.size() != 2)
    return InvalidArgumentError(dir +
                                ": an episode has 2 views (closed, opened) in rgb.txt; found " +
                                std::to_string(capture.size()));
  const FrameInfo& f0 = capture.frames()[0];
  const FrameInfo& f1 = capture.frames()[1];
  const std::optional<Eigen::Isometry3d> pose0 = f0.truth ? f0.truth : f0.pose_guess;
  const std::optional<Eigen::Isometry3d> pose1 = f1.truth ? f1.truth : f1.pose_guess;
  if (!pose0 || !pose1)
    return InvalidArgumentError(dir +
                                "/groundtruth.txt: no camera pose for the closed or opened view; "
                                "an episode needs both in the map frame");
  SOMKB_ASSIGN_OR_RETURN(View closed, capture.LoadView(0));
  SOMKB_ASSIGN_OR_RETURN(View opened, capture.LoadView(1));
  if (!closed.organised() || !opened.organised())
    return InvalidArgumentError(dir + ": episode views must be depth images (organised)");

  // 3. Temporal difference registration: the opened view onto the closed one
  // on the static scene; ICP's correspondence rejection leaves out the part.
  out.T_closed_opened = pose0->inverse() * *pose1;
  if (options.register_views) {
    PreprocessOptions pre;
    pre.features = false;
    pre.threads = 2;
    SOMKB_ASSIGN_OR_RETURN(ProcessedView p0, Preprocess(closed, pre));
    SOMKB_ASSIGN_OR_RETURN(ProcessedView p1, Preprocess(opened, pre));
    IcpOptions icp;
    icp.threads = 2;
    SOMKB_ASSIGN_OR_RETURN(
        PairResult reg,
        RegisterPointToPlane(p1.levels, p0.levels, pre.icp_levels, out.T_closed_opened, icp));
    out.T_closed_opened = reg.target_from_source;
    out.registration_fitness = reg.quality.fitness;
  }
  const Eigen::Isometry3d T_world_opened = *pose0 * out.T_closed_opened;
  DepthImage img{&closed, capture.intrinsics(), pose0->inverse()};

  // 4. The points that moved, kept when the inverse of the learnt motion
  // brings them back onto the closed scene (what the part showed closed).
  const Eigen::Isometry3d back = Motion(out.joint).inverse();
  std::vector<Vector3d> moved;  // closed configuration, map frame
  std::vector<bool> at_border;  // the point was seen near the opened image's border
  const int margin = 2 * options.pixel_stride;
  const int s = options.pixel_stride;
  for (int v = 0; v < opened.height; v += s)
    for (int u = 0; u < opened.width; u += s) {
      const Eigen::Vector3f& pc = opened.points[static_cast<std::size_t>(v) * opened.width + u];
      if (!pc.allFinite()) continue;
      const Vector3d pw = T_world_opened * pc.cast<double>();
      int pu = 0, pv = 0;
      double z = 0.0;
      if (!img.Project(pw, &pu, &pv, &z)) continue;
      const double sigma = options.depth_noise_coefficient * z * z;
      const double gate = std::max(options.moved_distance_m, options.depth_noise_sigmas * sigma);
      const double d_static = img.NearestWithin(pw, pu, pv, 1);
      if (!std::isfinite(d_static) || d_static <= gate) continue;
      ++out.moved_points;
      const Vector3d pb = back * pw;
      int bu = 0, bv = 0;
      double bz = 0.0;
      if (!img.Project(pb, &bu, &bv, &bz)) continue;
      if (img.NearestWithin(pb, bu, bv, 2) > options.back_projection_m) continue;
      moved.push_back(pb);
      at_border.push_back(u < margin || v < margin || u >= opened.width - margin ||
                          v >= opened.height - margin);
    }
  if (moved.empty() || out.joint.type == JointModelType::kRigid)
    return FailedPreconditionError(
        dir + ": nothing moved between the closed and the opened view (" +
        std::to_string(out.moved_points) + " changed points, joint " +
        JointModelTypeName(out.joint.type) + "); check that the part was opened in view");

  // 5. The largest cluster is the part.
  int count = 0;
  const std::vector<int> label = Components(moved, options.cluster_distance_m, &count);
  std::vector<int> sizes(count, 0);
  for (int l : label) ++sizes[l];
  const int biggest =
      static_cast<int>(std::max_element(sizes.begin(), sizes.end()) - sizes.begin());
  std::vector<Vector3d> part;
  std::vector<bool> part_at_border;
  for (std::size_t i = 0; i < moved.size(); ++i)
    if (label[i] == biggest) part.push_back(moved[i]), part_at_border.push_back(at_border[i]);
  out.cluster_points = static_cast<int>(part.size());

  // 6. The front: outward normal from the joint (the handle's first motion),
  // the outermost layer of the part along it, and its extent in the plane.
  const ArticulationModel& m = out.joint;
  MeasuredFront& fr = out.front;
  fr.normal =
      m.type == JointModelType::kPrismatic ? m.axis : m.axis.cross(m.start - m.origin).normalized();
  Vector3d up = Vector3d::UnitZ() - Vector3d::UnitZ().dot(fr.normal) * fr.normal;
  if (up.norm() < 0.3) up = Vector3d::UnitY() - Vector3d::UnitY().dot(fr.normal) * fr.normal;
  fr.height_axis = up.normalized();
  fr.width_axis = fr.normal.cross(fr.height_axis);
  std::vector<double> along;
  along.reserve(part.size());
  for (const Vector3d& p : part) along.push_back(p.dot(fr.normal));
  const double face = Percentile(along, 0.9);
  std::vector<double> us, vs;
  fr.complete = true;
  for (std::size_t i = 0; i < part.size(); ++i) {
    if (along[i] < face - 0.03) continue;
    if (part_at_border[i]) fr.complete = false;
    us.push_back(part[i].dot(fr.width_axis));
    vs.push_back(part[i].dot(fr.height_axis));
  }
  fr.points = static_cast<int>(us.size());
  const double u0 = Percentile(us, 0.002), u1 = Percentile(us, 0.998);
  const double v0 = Percentile(vs, 0.002), v1 = Percentile(vs, 0.998);
  fr.width_m = u1 - u0;
  fr.height_m = v1 - v0;
  fr.centre = 0.5 * (u0 + u1) * fr.width_axis + 0.5 * (v0 + v1) * fr.height_axis + face * fr.normal;
  if (m.type == JointModelType::kPrismatic) {
    const double behind = face - Percentile(along, 0.01);
    fr.depth_m = behind > 0.05 ? behind : 0.0;  // only the front seen: no box depth
  } else {
    const Vector3d off = m.origin - fr.centre;
    if (std::fabs(m.axis.dot(fr.height_axis)) > 0.7)
      // width_axis = normal x up points to the left of someone facing the front.
      fr.hinge_side = off.dot(fr.width_axis) > 0.0 ? "left" : "right";
    else
      fr.hinge_side = off.dot(fr.height_axis) > 0.0 ? "top" : "bottom";
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace somkb::mapping
