// SPDX-License-Identifier: BSD-3-Clause
//
// Opening episodes: joint learning, temporal difference registration, the
// moving part and its front. Both views come from one viewpoint, so the
// difference is taken in the closed view's depth image (a projection instead
// of a nearest-neighbour search), and the moving points are clustered on a
// voxel grid.
#include "somkb/mapping/episode.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <limits>
#include <numeric>
#include <unordered_map>
#include <utility>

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

// A point moved when farther than this from the other view's scene: SOM+'s
// 0.5 cm, or more where Kinect noise at depth z is larger.
double MovedGate(const EpisodeOptions& o, double z) {
  return std::max(o.moved_distance_m, o.depth_noise_sigmas * o.depth_noise_coefficient * z * z);
}

// The extent along the front's width and height axes of one pixel's
// footprint on the plane {x : normal . x = d}, at the pixel of `at`.
Eigen::Vector2d PixelFootprint(const CameraIntrinsics& K,
                               const Eigen::Isometry3d& T_world_cam,
                               const Vector3d& at,
                               const Vector3d& normal,
                               double d,
                               const Vector3d& w,
                               const Vector3d& h) {
  const Vector3d c = T_world_cam.inverse() * at;
  const double u = K.fx * c.x() / c.z() + K.cx, v = K.fy * c.y() / c.z() + K.cy;
  auto hit = [&](double pu, double pv) {
    const Vector3d ray = T_world_cam.linear() * Vector3d((pu - K.cx) / K.fx, (pv - K.cy) / K.fy, 1);
    const Vector3d o = T_world_cam.translation();
    return Vector3d(o + (d - normal.dot(o)) / normal.dot(ray) * ray);
  };
  const Vector3d du = hit(u + 0.5, v) - hit(u - 0.5, v);
  const Vector3d dv = hit(u, v + 0.5) - hit(u, v - 0.5);
  Eigen::Vector2d out(std::fabs(du.dot(w)) + std::fabs(dv.dot(w)),
                      std::fabs(du.dot(h)) + std::fabs(dv.dot(h)));
  if (!out.allFinite()) out.setZero();  // a plane seen edge-on: no correction
  return out;
}

// The front's edges along x: the median over strips across y (one
// footprint wide) of each strip's smallest and largest x. Each strip's
// extremes are its edge pixels; their median leaves out stray points and
// the depth noise that the extreme of all points would pick up.
std::pair<double, double> Extent(const std::vector<double>& x,
                                 const std::vector<double>& y,
                                 double footprint_y) {
  if (x.empty()) return {0.0, 0.0};
  const double bin = std::max(footprint_y, 1e-3);
  const double y0 = *std::min_element(y.begin(), y.end());
  std::unordered_map<std::int64_t, std::array<double, 3>> strips;  // min, max, count
  for (std::size_t i = 0; i < x.size(); ++i) {
    const auto k = static_cast<std::int64_t>((y[i] - y0) / bin);
    auto [it, fresh] = strips.try_emplace(k, std::array<double, 3>{x[i], x[i], 0.0});
    it->second[0] = std::min(it->second[0], x[i]);
    it->second[1] = std::max(it->second[1], x[i]);
    it->second[2] += 1.0;
  }
  std::vector<double> counts;
  for (const auto& [k, st] : strips) counts.push_back(st[2]);
  // Strips at the front's ends hold few points (cut by the edge): left out.
  const double need = 0.5 * Percentile(counts, 0.5);
  std::vector<double> lo, hi;
  for (const auto& [k, st] : strips)
    if (st[2] >= need) lo.push_back(st[0]), hi.push_back(st[1]);
  return {Percentile(lo, 0.5), Percentile(hi, 0.5)};
}

// CPU seconds of the whole process (ICP and preprocessing use two threads).
double ProcessCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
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
  if (registration_iterations < 1)
    return InvalidArgumentError("episode: registration_iterations must be at least 1");
  if (!(registration_voxel_m > 0.0))
    return InvalidArgumentError("episode: registration_voxel_m must be positive (e.g. 0.02)");
  if (!(max_registration_step_m >= 0.0) || !(max_registration_step_deg >= 0.0))
    return InvalidArgumentError("episode: max_registration_step_m/_deg must not be negative");
  if (front_pixel_stride < 1)
    return InvalidArgumentError("episode: front_pixel_stride must be at least 1");
  if (!(front_layer_m > 0.0))
    return InvalidArgumentError("episode: front_layer_m must be positive (e.g. 0.01)");
  if (!(hinge_tolerance_m >= 0.0))
    return InvalidArgumentError("episode: hinge_tolerance_m must not be negative");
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
  const double cpu_start = ProcessCpuSeconds();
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
  const auto register_start = std::chrono::steady_clock::now();
  out.read_seconds = std::chrono::duration<double>(register_start - start).count();
  if (options.register_views) {
    PreprocessOptions pre;
    pre.features = false;
    pre.threads = 2;
    // ICP runs on two coarse levels only: the 1 cm cloud, its outlier
    // removal and its normals took most of an episode's time and ICP never
    // used them.
    pre.voxel_size = options.registration_voxel_m;
    pre.outlier_neighbours = 0;
    pre.icp_levels = {2.0 * options.registration_voxel_m, options.registration_voxel_m};
    SOMKB_ASSIGN_OR_RETURN(ProcessedView p0, Preprocess(closed, pre));
    SOMKB_ASSIGN_OR_RETURN(ProcessedView p1, Preprocess(opened, pre));
    IcpOptions icp;
    icp.threads = 2;
    // Both views share a viewpoint: ICP converges in a few iterations or
    // is following the part (it then ran 40 iterations, 7 s, to be rejected).
    icp.max_iterations = options.registration_iterations;
    SOMKB_ASSIGN_OR_RETURN(
        PairResult reg,
        RegisterPointToPlane(p1.levels, p0.levels, pre.icp_levels, out.T_closed_opened, icp));
    // Both views come from one viewpoint: a large correction means ICP
    // followed the moving part (a door filling the view), not the scene.
    const Eigen::Isometry3d step = out.T_closed_opened.inverse() * reg.target_from_source;
    const double angle = Eigen::AngleAxisd(step.linear()).angle();
    if (step.translation().norm() <= options.max_registration_step_m &&
        angle <= options.max_registration_step_deg * 3.14159265358979 / 180.0) {
      out.T_closed_opened = reg.target_from_source;
      out.registration_fitness = reg.quality.fitness;
    } else {
      out.registration_rejected = true;
    }
  }
  out.register_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - register_start).count();
  const Eigen::Isometry3d T_world_opened = *pose0 * out.T_closed_opened;
  const Eigen::Isometry3d T_world_closed = *pose0;
  const DepthImage img{&closed, capture.intrinsics(), T_world_closed.inverse()};
  const DepthImage img1{&opened, capture.intrinsics(), T_world_opened.inverse()};

  // 4. The points of the opened view that moved. Those the inverse of the
  // learnt motion brings back onto the closed scene give a drawer's depth
  // (its opened box) and mark the closed pixels the part covered.
  const Eigen::Isometry3d forward = Motion(out.joint);
  const Eigen::Isometry3d back = forward.inverse();
  std::vector<Vector3d> moved;         // back-projected: closed configuration, map frame
  std::vector<Vector3d> opened_moved;  // as seen opened, map frame
  std::vector<bool> opened_at_border;
  std::vector<char> covered(static_cast<std::size_t>(closed.width) * closed.height, 0);
  const int s = options.pixel_stride;
  const int margin = 2 * s;
  for (int v = 0; v < opened.height; v += s)
    for (int u = 0; u < opened.width; u += s) {
      const Eigen::Vector3f& pc = opened.points[static_cast<std::size_t>(v) * opened.width + u];
      if (!pc.allFinite()) continue;
      const Vector3d pw = T_world_opened * pc.cast<double>();
      int pu = 0, pv = 0;
      double z = 0.0;
      if (!img.Project(pw, &pu, &pv, &z)) continue;
      if (img.NearestWithin(pw, pu, pv, 1) <= MovedGate(options, z)) continue;
      ++out.moved_points;
      opened_moved.push_back(pw);
      opened_at_border.push_back(u < margin || v < margin || u >= opened.width - margin ||
                                 v >= opened.height - margin);
      const Vector3d pb = back * pw;
      int bu = 0, bv = 0;
      double bz = 0.0;
      if (!img.Project(pb, &bu, &bv, &bz)) continue;
      if (img.NearestWithin(pb, bu, bv, 2) > options.back_projection_m) continue;
      moved.push_back(pb);
      for (int dv = -s; dv <= s; ++dv)
        for (int du = -s; du <= s; ++du) {
          const int x = bu + du, y = bv + dv;
          if (x >= 0 && y >= 0 && x < closed.width && y < closed.height)
            covered[static_cast<std::size_t>(y) * closed.width + x] = 1;
        }
    }
  if (moved.empty() || out.joint.type == JointModelType::kRigid)
    return FailedPreconditionError(
        dir + ": nothing moved between the closed and the opened view (" +
        std::to_string(out.moved_points) + " changed points, joint " +
        JointModelTypeName(out.joint.type) + "); check that the part was opened in view");

  // 5. The front's points, where the front is seen whole and alone.
  const ArticulationModel& m = out.joint;
  const bool revolute = m.type == JointModelType::kRevolute;
  Vector3d free_dir = Vector3d::Zero();  // from the hinge towards the handle, across the axis
  if (revolute) {
    const Vector3d r = m.start - m.origin;
    free_dir = (r - r.dot(m.axis) * m.axis).normalized();
  }
  Vector3d n0 = m.type == JointModelType::kPrismatic ? m.axis : m.axis.cross(free_dir);
  n0.normalize();
  std::vector<Vector3d> cand;
  std::vector<bool> cand_at_border;
  Eigen::Isometry3d T_world_seen = T_world_closed;  // the camera the front is measured in
  int stride_seen = s;
  if (revolute) {
    // A door: from the closed view, its points that are gone in the opened
    // view, that the opened door covers when turned back by the learnt
    // motion, and that lie on the handle's side of the hinge. The opened
    // view's own difference cannot tell the door from what it uncovers: the
    // carcass side, turned back, lands on the front plane beyond the hinge
    // (doors came out up to 0.3 m wide). Checking instead that the motion
    // carries a point onto the opened door fails where the camera sees the
    // opened door's inner face at a slant or not at all (no depth beyond
    // 78 degrees of incidence).
    const int fs_ = options.front_pixel_stride;
    stride_seen = fs_;
    const int fmargin = 2 * fs_;
    for (int v = 0; v < closed.height; v += fs_)
      for (int u = 0; u < closed.width; u += fs_) {
        if (!covered[static_cast<std::size_t>(v) * closed.width + u]) continue;
        const Eigen::Vector3f& pc = closed.points[static_cast<std::size_t>(v) * closed.width + u];
        if (!pc.allFinite()) continue;
        const Vector3d pw = T_world_closed * pc.cast<double>();
        if ((pw - m.origin).dot(free_dir) < -options.hinge_tolerance_m) continue;
        int ou = 0, ov = 0;
        double oz = 0.0;
        if (!img1.Project(pw, &ou, &ov, &oz)) continue;
        if (img1.NearestWithin(pw, ou, ov, 1) <= MovedGate(options, pc.z())) continue;
        // Turned open, the point must stay in view, or the view cut the door.
        const Vector3d pf = forward * pw;
        int fu = 0, fv = 0;
        double fz = 0.0;
        const bool in_view = img1.Project(pf, &fu, &fv, &fz);
        cand.push_back(pw);
        cand_at_border.push_back(!in_view || u < fmargin || v < fmargin ||
                                 u >= closed.width - fmargin || v >= closed.height - fmargin ||
                                 fu < fmargin || fv < fmargin || fu >= opened.width - fmargin ||
                                 fv >= opened.height - fmargin);
      }
  } else {
    // A drawer: its front pulled out is the outermost layer of what moved in
    // the opened view, seen whole and with nothing static in front of it
    // (turned back by a slightly wrong learnt motion, its edges would not
    // meet the closed front's).
    T_world_seen = T_world_opened;
    std::vector<double> along;
    along.reserve(opened_moved.size());
    for (const Vector3d& p : opened_moved) along.push_back(p.dot(n0));
    double face = Percentile(along, 0.9);
    std::vector<double> near;
    for (double a : along)
      if (std::fabs(a - face) < 2.0 * options.front_layer_m) near.push_back(a);
    face = Percentile(near, 0.5);
    for (std::size_t i = 0; i < opened_moved.size(); ++i)
      if (std::fabs(along[i] - face) < options.front_layer_m)
        cand.push_back(opened_moved[i]), cand_at_border.push_back(opened_at_border[i]);
  }
  if (cand.empty())
    return FailedPreconditionError(
        dir + ": no point of the front moved with the learnt " + JointModelTypeName(m.type) +
        " joint; the trajectory and the views disagree (check the episode's camera poses)");

  // The largest cluster is the part's front (with its handle).
  int count = 0;
  const std::vector<int> label = Components(cand, options.cluster_distance_m, &count);
  std::vector<int> sizes(count, 0);
  for (int l : label) ++sizes[l];
  const int biggest =
      static_cast<int>(std::max_element(sizes.begin(), sizes.end()) - sizes.begin());
  std::vector<Vector3d> part;
  std::vector<bool> part_at_border;
  for (std::size_t i = 0; i < cand.size(); ++i)
    if (label[i] == biggest) part.push_back(cand[i]), part_at_border.push_back(cand_at_border[i]);
  out.cluster_points = static_cast<int>(part.size());

  // 6. The front plane: the layer of the part around its median along the
  // joint's outward normal (the handle stands proud of it), refined by the
  // layer's own normal (the joint's is tilted by the handle's offset).
  MeasuredFront& fr = out.front;
  std::vector<double> along;
  along.reserve(part.size());
  for (const Vector3d& p : part) along.push_back(p.dot(n0));
  const double mid = Percentile(along, 0.5);
  std::vector<Vector3d> face;
  std::vector<bool> face_at_border;
  for (std::size_t i = 0; i < part.size(); ++i)
    if (std::fabs(along[i] - mid) < options.front_layer_m)
      face.push_back(part[i]), face_at_border.push_back(part_at_border[i]);
  Vector3d mean = Vector3d::Zero();
  for (const Vector3d& p : face) mean += p;
  mean /= static_cast<double>(face.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const Vector3d& p : face) cov += (p - mean) * (p - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> pca(cov);
  fr.normal = pca.eigenvectors().col(0);
  // Too few points, or a layer tilted far from the joint's normal: keep that.
  if (face.size() < 10 || std::fabs(fr.normal.dot(n0)) < std::cos(10.0 * 3.14159265358979 / 180.0))
    fr.normal = n0;
  if (fr.normal.dot(n0) < 0.0) fr.normal = -fr.normal;
  Vector3d up = Vector3d::UnitZ() - Vector3d::UnitZ().dot(fr.normal) * fr.normal;
  if (up.norm() < 0.3) up = Vector3d::UnitY() - Vector3d::UnitY().dot(fr.normal) * fr.normal;
  fr.height_axis = up.normalized();
  fr.width_axis = fr.normal.cross(fr.height_axis);
  fr.complete = true;
  std::vector<double> us, vs, ns;
  for (std::size_t i = 0; i < face.size(); ++i) {
    if (face_at_border[i]) fr.complete = false;
    us.push_back(face[i].dot(fr.width_axis));
    vs.push_back(face[i].dot(fr.height_axis));
    ns.push_back(face[i].dot(fr.normal));
  }
  fr.points = static_cast<int>(us.size());
  const double plane_d = Percentile(ns, 0.5);
  // Each sample stands for its pixel's footprint on the plane: the outermost
  // samples lie half a footprint inside the front's edges.
  const Eigen::Vector2d foot = static_cast<double>(stride_seen) *
                               PixelFootprint(capture.intrinsics(), T_world_seen, mean, fr.normal,
                                              plane_d, fr.width_axis, fr.height_axis);
  const auto [u0, u1] = Extent(us, vs, foot.y());
  const auto [v0, v1] = Extent(vs, us, foot.x());
  fr.width_m = u1 - u0 + foot.x();
  fr.height_m = v1 - v0 + foot.y();
  fr.centre =
      0.5 * (u0 + u1) * fr.width_axis + 0.5 * (v0 + v1) * fr.height_axis + plane_d * fr.normal;
  if (!revolute) {
    fr.centre = back * fr.centre;  // measured pulled out; the front is closed
    std::vector<double> depth_along;
    depth_along.reserve(moved.size());
    for (const Vector3d& p : moved) {
      const Vector3d d = p - fr.centre;
      if (std::fabs(d.dot(fr.width_axis)) <= 0.5 * fr.width_m &&
          std::fabs(d.dot(fr.height_axis)) <= 0.5 * fr.height_m)
        depth_along.push_back(d.dot(fr.normal));
    }
    const double behind = -Percentile(depth_along, 0.01);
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
  out.cpu_seconds = ProcessCpuSeconds() - cpu_start;
  return out;
}

}  // namespace somkb::mapping
