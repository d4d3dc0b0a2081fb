// SPDX-License-Identifier: BSD-3-Clause
//
// Interpretation (see interpret.h), stage 1: planes of every view merged in
// the world into map planes with extents, the floor and the room frame, and
// the plane classes. Fronts, handles and cabinets are fronts.cc's.
#include "somkb/mapping/interpret.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <map>
#include <mutex>
#include <thread>
#include <unordered_set>

#include "interpret_internal.h"

namespace somkb::mapping {
namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

// A view plane moved into the world, with a sparse sample of its points for extents.
struct WorldPlane {
  PlaneFit fit;
  PointMoments moments;
  std::vector<Eigen::Vector3d> sample;
  int view = -1;
  int pixels = 0;
};

struct CellKey {
  int x, y;
  bool operator==(const CellKey& o) const { return x == o.x && y == o.y; }
};
struct CellHash {
  std::size_t operator()(const CellKey& k) const {
    return std::hash<long long>()((static_cast<long long>(k.x) << 32) ^ (k.y & 0xffffffffLL));
  }
};

// A map plane while it is being built: a fixed frame from its first view
// plane, and the occupied raster cells in that frame.
struct Builder {
  MapPlane plane;
  Eigen::Isometry3d frame, frame_inverse;
  std::unordered_set<CellKey, CellHash> cells;
  // The cells within one cell of an occupied one: touching is one look-up.
  std::unordered_set<CellKey, CellHash> near;
  void Occupy(const CellKey& k) {
    if (!cells.insert(k).second) return;
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) near.insert({k.x + dx, k.y + dy});
  }
};

Eigen::Isometry3d PlaneFrame(const Eigen::Vector3d& normal,
                             const Eigen::Vector3d& origin,
                             const Eigen::Vector3d& up) {
  // x is a viewer's right (up x n) for vertical planes; any in-plane axis otherwise.
  Eigen::Vector3d x = up.cross(normal);
  if (x.norm() < 0.3) x = normal.unitOrthogonal();
  x.normalize();
  const Eigen::Vector3d y = normal.cross(x).normalized();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear().col(0) = x;
  T.linear().col(1) = y;
  T.linear().col(2) = normal;
  T.translation() = origin;
  return T;
}

}  // namespace

const char* PlaneClassName(PlaneClass c) {
  switch (c) {
    case PlaneClass::kFloor:
      return "floor";
    case PlaneClass::kCeiling:
      return "ceiling";
    case PlaneClass::kWall:
      return "wall";
    case PlaneClass::kSupport:
      return "support";
    case PlaneClass::kFront:
      return "front";
    case PlaneClass::kOther:
      return "other";
  }
  return "other";
}

const char* FrontClassName(FrontClass c) {
  switch (c) {
    case FrontClass::kDrawer:
      return "Drawer";
    case FrontClass::kDoor:
      return "Door";
    case FrontClass::kAppliance:
      return "ApplianceFront";
  }
  return "Door";
}

Status InterpretOptions::Validate() const {
  SOMKB_RETURN_IF_ERROR(segment.Validate());
  auto bad = [](const char* f, const char* need) {
    return InvalidArgumentError(std::string("interpret: ") + f + " must be " + need);
  };
  if (!(merge_angle_deg > 0 && merge_angle_deg < 45)) return bad("merge_angle_deg", "in (0, 45)");
  if (!(merge_offset > 0)) return bad("merge_offset", "> 0 m");
  if (!(extent_cell > 0.005)) return bad("extent_cell", "> 0.005 m");
  if (!(front_cell >= 0.001 && front_cell <= 0.02)) return bad("front_cell", "in [0.001, 0.02] m");
  if (!(handle_min_proud > 0 && handle_max_proud > handle_min_proud))
    return bad("handle_min_proud/handle_max_proud", "0 < min < max (m)");
  if (min_view_pixels < 10) return bad("min_view_pixels", ">= 10");
  if (max_views < 0) return bad("max_views", ">= 0");
  return Status::Ok();
}

Result<SemanticMap> Interpret(const std::vector<PosedView>& views,
                              const Eigen::Vector3d& up_hint_in,
                              const InterpretOptions& o) {
  SOMKB_RETURN_IF_ERROR(o.Validate());
  const auto start = Clock::now();
  if (views.empty()) return InvalidArgumentError("interpret: no views");
  for (std::size_t i = 0; i < views.size(); ++i) {
    if (!views[i].view.organised()) {
      return InvalidArgumentError("interpret: view " + std::to_string(i) + " (" +
                                  views[i].view.info.depth_path +
                                  ") is not organised; interpretation needs depth images");
    }
  }
  const Eigen::Vector3d up_hint = up_hint_in.normalized();
  SemanticMap map;
  map.views = views.size();
  auto progress = [&](const char* stage, std::size_t d, std::size_t t) {
    if (o.progress) o.progress(stage, d, t);
  };

  // 1. Planes of every view, in the world (two workers).
  std::vector<std::vector<WorldPlane>> per_view(views.size());
  std::vector<double> seg_time(views.size(), 0.0);
  std::vector<Status> errors(views.size());
  std::atomic<std::size_t> next{0}, done{0};
  auto work = [&](bool main_thread) {
    for (;;) {
      const std::size_t i = next.fetch_add(1);
      if (i >= views.size()) break;
      const auto t0 = Clock::now();
      auto seg = SegmentPlanes(views[i].view, o.segment);
      seg_time[i] = Seconds(t0);
      if (!seg.ok()) {
        errors[i] = seg.status();
        continue;
      }
      const Eigen::Isometry3d& T = views[i].T_world_camera;
      std::vector<int> index(seg->planes.size(), -1);
      for (std::size_t k = 0; k < seg->planes.size(); ++k) {
        const ViewPlane& vp = seg->planes[k];
        if (vp.pixels < o.min_view_pixels) continue;
        WorldPlane w;
        w.view = static_cast<int>(i);
        w.pixels = vp.pixels;
        w.moments = vp.moments.Transformed(T);
        w.fit = FitPlane(w.moments);
        const Eigen::Vector3d n_cam = T.linear() * vp.fit.normal;
        if (w.fit.normal.dot(n_cam) < 0) {
          w.fit.normal = -w.fit.normal;
          w.fit.d = -w.fit.d;
        }
        index[k] = static_cast<int>(per_view[i].size());
        per_view[i].push_back(std::move(w));
      }
      const View& v = views[i].view;
      for (int y = 0; y < v.height; y += 4) {
        for (int x = 0; x < v.width; x += 4) {
          const std::size_t p = static_cast<std::size_t>(y) * v.width + x;
          const int l = seg->labels[p];
          if (l < 0 || index[l] < 0) continue;
          per_view[i][index[l]].sample.push_back(T * v.points[p].cast<double>());
        }
      }
      const std::size_t d = done.fetch_add(1) + 1;
      if (main_thread) progress("planes", d, views.size());
    }
  };
  {
    std::vector<std::thread> pool;
    if (views.size() > 1) pool.emplace_back(work, false);
    work(true);
    for (auto& t : pool) t.join();
  }
  for (std::size_t i = 0; i < views.size(); ++i) {
    if (!errors[i].ok()) return errors[i];
    map.segment_seconds += seg_time[i];
  }

  // 2. Merge into map planes: same orientation and offset, and touching
  // what the map plane already covers (coplanar surfaces apart stay apart).
  std::vector<WorldPlane*> all;
  for (auto& pv : per_view)
    for (auto& w : pv) all.push_back(&w);
  std::stable_sort(all.begin(), all.end(),
                   [](const WorldPlane* a, const WorldPlane* b) { return a->pixels > b->pixels; });
  const double cos_merge = std::cos(o.merge_angle_deg * M_PI / 180.0);
  const double cell = o.extent_cell;
  std::vector<Builder> builders;
  auto key_of = [&](const Builder& b, const Eigen::Vector3d& p) {
    const Eigen::Vector3d l = b.frame_inverse * p;
    return CellKey{static_cast<int>(std::floor(l.x() / cell)),
                   static_cast<int>(std::floor(l.y() / cell))};
  };
  for (WorldPlane* w : all) {
    int best = -1;
    double best_touch = 0.0;
    for (std::size_t b = 0; b < builders.size(); ++b) {
      const MapPlane& m = builders[b].plane;
      if (m.fit.normal.dot(w->fit.normal) < cos_merge) continue;
      if (std::abs(m.fit.normal.dot(w->moments.Mean()) + m.fit.d) > o.merge_offset) continue;
      if (std::abs(w->fit.normal.dot(m.moments.Mean()) + w->fit.d) > o.merge_offset) continue;
      // Touching: a share of its sample within one cell of an occupied cell.
      int touch = 0;
      for (const auto& p : w->sample) touch += builders[b].near.count(key_of(builders[b], p)) > 0;
      const double share = w->sample.empty() ? 0.0 : static_cast<double>(touch) / w->sample.size();
      if (share > 0.05 && share > best_touch) {
        best_touch = share;
        best = static_cast<int>(b);
      }
    }
    if (best < 0) {
      Builder nb;
      nb.plane.fit = w->fit;
      nb.frame = PlaneFrame(w->fit.normal, w->moments.Mean(), up_hint);
      nb.frame_inverse = nb.frame.inverse();
      builders.push_back(std::move(nb));
      best = static_cast<int>(builders.size()) - 1;
    }
    Builder& b = builders[best];
    b.plane.moments.Add(w->moments);
    const Eigen::Vector3d old = b.plane.fit.normal;
    b.plane.fit = FitPlane(b.plane.moments);
    if (b.plane.fit.normal.dot(old) < 0) {
      b.plane.fit.normal = -b.plane.fit.normal;
      b.plane.fit.d = -b.plane.fit.d;
    }
    if (std::find(b.plane.views.begin(), b.plane.views.end(), w->view) == b.plane.views.end())
      b.plane.views.push_back(w->view);
    for (const auto& p : w->sample) b.Occupy(key_of(b, p));
  }

  // 3. Floor and room frame.
  Eigen::Vector3d cam_mean = Eigen::Vector3d::Zero();
  for (const auto& v : views) cam_mean += v.T_world_camera.translation();
  cam_mean /= static_cast<double>(views.size());
  const double cell_area = cell * cell;
  int floor = -1;
  double floor_height = 0;
  for (std::size_t b = 0; b < builders.size(); ++b) {
    const MapPlane& m = builders[b].plane;
    const double area = builders[b].cells.size() * cell_area;
    if (area < 0.3 || m.fit.normal.dot(up_hint) < std::cos(40.0 * M_PI / 180.0)) continue;
    // Height of the cameras above it: a Kinect on a robot's head or in a hand.
    const double below = m.fit.normal.dot(cam_mean) + m.fit.d;
    if (below < 0.7 || below > 2.6) continue;
    if (floor < 0 || below > floor_height + 0.1 ||
        (below > floor_height - 0.1 && area > builders[floor].cells.size() * cell_area)) {
      floor = static_cast<int>(b);
      floor_height = below;
    }
  }
  Eigen::Vector3d up = up_hint;
  double floor_d = 0;
  if (floor >= 0) {
    map.floor_found = true;
    up = builders[floor].plane.fit.normal;
    floor_d = builders[floor].plane.fit.d;
  } else {
    floor_d = -(up.dot(cam_mean) - 1.5);  // a guess only used for classes
  }
  map.up = up;
  const double sin_vertical = std::sin(12.0 * M_PI / 180.0);
  const double cos_horizontal = std::cos(12.0 * M_PI / 180.0);

  // Finish the planes: re-frame with the final up, extents, area, hull.
  for (Builder& b : builders) {
    MapPlane& m = b.plane;
    m.area = b.cells.size() * cell_area;
    m.T_world_plane = PlaneFrame(m.fit.normal, m.moments.Mean(), up);
    const Eigen::Isometry3d to_plane = m.T_world_plane.inverse() * b.frame;
    std::vector<Eigen::Vector2d> centres;
    centres.reserve(b.cells.size());
    m.min = Eigen::Vector2d::Constant(1e9);
    m.max = Eigen::Vector2d::Constant(-1e9);
    for (const CellKey& k : b.cells) {
      const Eigen::Vector3d l =
          to_plane * Eigen::Vector3d((k.x + 0.5) * cell, (k.y + 0.5) * cell, 0.0);
      const Eigen::Vector2d c = l.head<2>();
      centres.push_back(c);
      m.min = m.min.cwiseMin(c - Eigen::Vector2d::Constant(0.5 * cell));
      m.max = m.max.cwiseMax(c + Eigen::Vector2d::Constant(0.5 * cell));
    }
    m.hull = internal::ConvexHull2d(std::move(centres));
  }

  // Classes. A wall bounds the room: almost every map point is on its front side.
  double total_n = 0;
  for (const Builder& b : builders) total_n += b.plane.moments.n;
  for (std::size_t bi = 0; bi < builders.size(); ++bi) {
    MapPlane& m = builders[bi].plane;
    if (m.area < o.min_plane_area) continue;
    const double nu = m.fit.normal.dot(up);
    const double height = up.dot(m.moments.Mean()) + floor_d;  // above the floor
    if (static_cast<int>(bi) == floor) {
      m.klass = PlaneClass::kFloor;
    } else if (nu > cos_horizontal) {
      m.klass = std::abs(height) < 0.05          ? PlaneClass::kFloor
                : (height > 0.1 && height < 2.3) ? PlaneClass::kSupport
                                                 : PlaneClass::kOther;
    } else if (nu < -cos_horizontal) {
      m.klass = (height > 1.9 && m.area > 0.5) ? PlaneClass::kCeiling : PlaneClass::kOther;
    } else if (std::abs(nu) < sin_vertical) {
      double behind = 0;
      for (const Builder& b : builders) {
        const Eigen::Vector3d c = b.plane.moments.Mean();
        if (m.fit.normal.dot(c) + m.fit.d < -0.05) behind += b.plane.moments.n;
      }
      const double tall = m.max.y() - m.min.y();
      if (behind < 0.03 * total_n && (tall > 1.0 || m.area > 1.0))
        m.klass = PlaneClass::kWall;
      else if (tall < 2.3)
        m.klass = PlaneClass::kFront;
    }
  }
  // A front stands out of the room: no cabinet front lies on a wall (a patch
  // of wall a registration error of a few mm kept from merging with it), nor
  // inside a counter top's footprint (a sink's back wall, below the counter
  // and with the counter again beyond the sink's opening in front of it).
  for (Builder& f : builders) {
    MapPlane& m = f.plane;
    if (m.klass != PlaneClass::kFront) continue;
    const Eigen::Vector3d c = m.moments.Mean();
    for (const Builder& w : builders) {
      if (w.plane.klass != PlaneClass::kWall || w.plane.fit.normal.dot(m.fit.normal) < cos_merge ||
          std::abs(w.plane.fit.normal.dot(c) + w.plane.fit.d) > 2 * o.merge_offset)
        continue;
      m.klass = PlaneClass::kWall;
      break;
    }
    if (m.klass != PlaneClass::kFront) continue;
    const double top = up.dot(m.T_world_plane * Eigen::Vector3d(0, m.max.y(), 0));
    for (const Builder& s : builders) {
      if (s.plane.klass != PlaneClass::kSupport) continue;
      const double h = up.dot(s.plane.moments.Mean());
      if (h < top - 0.05 || h > top + 0.1) continue;
      // The counter in front of it (from 15 cm: a counter's overhang is
      // less), past a sink's opening (up to 60 cm).
      int covered = 0;
      for (double ahead = 0.15; ahead < 0.65; ahead += 0.05)
        covered += s.cells.count(key_of(s, c + ahead * m.fit.normal + up * (h - up.dot(c)))) > 0;
      if (covered >= 2) {
        m.klass = PlaneClass::kOther;
        break;
      }
    }
  }
  for (Builder& b : builders)
    if (b.plane.area >= o.min_plane_area) map.planes.push_back(std::move(b.plane));
  std::sort(map.planes.begin(), map.planes.end(),
            [](const MapPlane& a, const MapPlane& b) { return a.area > b.area; });

  // Room frame: z up on the floor, x along the longest wall.
  Eigen::Vector3d x_axis = up.unitOrthogonal();
  double longest = 0;
  Eigen::Vector3d origin = cam_mean - up * (up.dot(cam_mean) + floor_d);
  for (const MapPlane& m : map.planes) {
    if (m.klass != PlaneClass::kWall) continue;
    const double len = m.max.x() - m.min.x();
    if (len > longest) {
      longest = len;
      x_axis = m.T_world_plane.linear().col(0);
      const Eigen::Vector3d c = m.T_world_plane * Eigen::Vector3d(m.min.x(), 0, 0);
      origin = c - up * (up.dot(c) + floor_d);
    }
  }
  x_axis = (x_axis - up * up.dot(x_axis)).normalized();
  map.T_world_room.linear().col(0) = x_axis;
  map.T_world_room.linear().col(1) = up.cross(x_axis);
  map.T_world_room.linear().col(2) = up;
  map.T_world_room.translation() = origin;

  // 4. Fronts, handles, cabinets.
  progress("fronts", 0, 1);
  SOMKB_RETURN_IF_ERROR(internal::FindFrontsAndHandles(views, o, map));
  progress("fronts", 1, 1);
  // 5. Objects on the supports.
  progress("objects", 0, 1);
  SOMKB_ASSIGN_OR_RETURN(map.objects, FindSurfaceObjects(views, map, o.objects));
  progress("objects", 1, 1);
  map.seconds = Seconds(start);
  return map;
}

Result<SemanticMap> InterpretCapture(const Capture& capture,
                                     const std::vector<Eigen::Isometry3d>& poses,
                                     const InterpretOptions& options) {
  if (poses.size() != capture.size()) {
    return InvalidArgumentError("interpret: " + std::to_string(poses.size()) + " poses for " +
                                std::to_string(capture.size()) + " views of " + capture.dir() +
                                "; pass one pose per view (the import's trajectory)");
  }
  std::size_t stride = 1;
  if (options.max_views > 0 && capture.size() > static_cast<std::size_t>(options.max_views))
    stride = (capture.size() + options.max_views - 1) / options.max_views;
  std::vector<PosedView> views;
  for (std::size_t i = 0; i < capture.size(); i += stride) {
    SOMKB_ASSIGN_OR_RETURN(View v, capture.LoadView(i));
    views.push_back({std::move(v), capture.intrinsics(), poses[i]});
  }
  const Eigen::Vector3d up = capture.kind() == CaptureKind::kSimulator || capture.has_pose_guess()
                                 ? Eigen::Vector3d::UnitZ()
                                 : (poses.front().linear() * -Eigen::Vector3d::UnitY()).eval();
  return Interpret(views, up, options);
}

namespace internal {

// Andrew's monotone chain.
std::vector<Eigen::Vector2d> ConvexHull2d(std::vector<Eigen::Vector2d> p) {
  std::sort(p.begin(), p.end(), [](const auto& a, const auto& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  p.erase(std::unique(p.begin(), p.end()), p.end());
  if (p.size() < 3) return p;
  auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
  };
  std::vector<Eigen::Vector2d> h(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(h[k - 2], h[k - 1], p[i - 1]) <= 0) --k;
    h[k++] = p[i - 1];
  }
  h.resize(k - 1);
  return h;
}

}  // namespace internal

}  // namespace somkb::mapping
