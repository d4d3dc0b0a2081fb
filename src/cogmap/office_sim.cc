// SPDX-License-Identifier: BSD-3-Clause
//
// Office-floor simulator: layout, objects, robot run, files.
#include "somkb/cogmap/office_sim.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <numbers>
#include <random>
#include <set>
#include <sstream>

#include "somkb/cogmap/carmen_log.h"

namespace somkb::cogmap {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kCorridorHalfWidth = 1.0;

struct TypeSpec {
  const char* type;
  double z;           // m, centre height
  double foot_x = 0;  // m, laser footprint (0: none)
  double foot_y = 0;
  bool movable = true;
};

const std::vector<TypeSpec>& Types() {
  static const std::vector<TypeSpec> types = {{"table", 0.72, 1.2, 0.7, false},
                                              {"shelf", 1.0, 1.0, 0.4, false},
                                              {"copier", 0.55, 0.6, 0.6, false},
                                              {"chair", 0.45},
                                              {"mug", 0.8},
                                              {"tea", 0.85},
                                              {"book", 0.8},
                                              {"carton", 0.3},
                                              {"xerox", 0.35},
                                              {"logitech", 0.8},
                                              {"elrob", 0.5},
                                              {"cartridge", 0.15}};
  return types;
}

const TypeSpec& Spec(const std::string& type) {
  for (const TypeSpec& t : Types()) {
    if (type == t.type) return t;
  }
  return Types()[3];
}

void AddBox(std::vector<Segment2>* walls, const Eigen::Vector2d& c, double sx, double sy) {
  const Eigen::Vector2d p[4] = {
      c + Eigen::Vector2d(-sx / 2, -sy / 2), c + Eigen::Vector2d(sx / 2, -sy / 2),
      c + Eigen::Vector2d(sx / 2, sy / 2), c + Eigen::Vector2d(-sx / 2, sy / 2)};
  for (int k = 0; k < 4; ++k) walls->push_back({p[k], p[(k + 1) % 4]});
}

// A horizontal wall from x0 to x1 at y with door gaps [gx0, gx1].
void AddWallWithGaps(std::vector<Segment2>* walls,
                     double x0,
                     double x1,
                     double y,
                     std::vector<std::pair<double, double>> gaps) {
  std::sort(gaps.begin(), gaps.end());
  double x = x0;
  for (const auto& [g0, g1] : gaps) {
    if (g0 > x) walls->push_back({{x, y}, {g0, y}});
    x = g1;
  }
  if (x1 > x) walls->push_back({{x, y}, {x1, y}});
}

Eigen::Vector2d RoomCentre(const SimPlace& p) { return 0.5 * (p.min + p.max); }

// Inward unit normal of a room's door (from the corridor into the room).
double RoomSide(const SimPlace& p) { return p.min.y() > 0 ? 1.0 : -1.0; }

double SegmentDistance(const Eigen::Vector2d& p,
                       const Eigen::Vector2d& a,
                       const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (a + t * ab - p).norm();
}

// Draws a position for `type` in place `pi` clear of the robot's path.
Eigen::Vector3d PlaceObject(const OfficeFloor& f,
                            int pi,
                            const std::string& type,
                            const std::vector<SimObject>& others,
                            std::mt19937& rng) {
  const SimPlace& p = f.places[pi];
  const TypeSpec& spec = Spec(type);
  std::uniform_real_distribution<double> u(0, 1);
  Eigen::Vector2d best = RoomCentre(p);
  for (int attempt = 0; attempt < 200; ++attempt) {
    Eigen::Vector2d q;
    if (pi == 0) {
      // Along the corridor walls, away from the doors.
      q = Eigen::Vector2d(p.min.x() + 1.0 + u(rng) * (p.max.x() - p.min.x() - 2.0),
                          (u(rng) < 0.5 ? -1 : 1) * (kCorridorHalfWidth - 0.2));
      bool clear = true;
      for (const SimDoor& d : f.doors)
        clear = clear && std::abs(d.a.x() + d.b.x() - 2 * q.x()) > 2.6;
      for (const SimObject& o : others) {
        clear = clear && (o.place != 0 || (o.position.head<2>() - q).norm() > 0.8);
      }
      if (!clear) continue;
      best = q;
      break;
    }
    const double margin = 0.25 + std::max(spec.foot_x, spec.foot_y) / 2;
    if (type == "shelf") {
      // Against the back wall.
      const double yb = RoomSide(p) > 0 ? p.max.y() - 0.25 : p.min.y() + 0.25;
      q = Eigen::Vector2d(p.min.x() + margin + u(rng) * (p.max.x() - p.min.x() - 2 * margin), yb);
    } else {
      q = Eigen::Vector2d(p.min.x() + margin + u(rng) * (p.max.x() - p.min.x() - 2 * margin),
                          p.min.y() + margin + u(rng) * (p.max.y() - p.min.y() - 2 * margin));
    }
    const SimDoor& d = f.doors[p.door];
    const Eigen::Vector2d door = 0.5 * (d.a + d.b);
    const double clearance = 0.75 + std::max(spec.foot_x, spec.foot_y) / 2;
    if (SegmentDistance(q, door, RoomCentre(p)) < clearance) continue;
    if ((q - RoomCentre(p)).norm() < clearance + 0.2) continue;
    bool clear = true;
    for (const SimObject& o : others) {
      if (o.place != pi) continue;
      const double need = 0.35 + (Spec(o.type).foot_x + spec.foot_x) / 2;
      clear = clear && (o.position.head<2>() - q).norm() > need;
    }
    if (!clear) continue;
    best = q;
    break;
  }
  return {best.x(), best.y(), spec.z};
}

void AddObjects(OfficeFloor& f, int pi, const std::vector<std::string>& types, std::mt19937& rng) {
  for (const std::string& t : types) {
    SimObject o;
    o.id = static_cast<int>(f.objects.size()) + 1;
    o.type = t;
    o.place = pi;
    o.movable = Spec(t).movable;
    o.position = PlaceObject(f, pi, t, f.objects, rng);
    f.objects.push_back(o);
  }
}

// Rooms along both sides of a corridor from x = 0; doors at `door_offsets`.
OfficeFloor Layout(const std::vector<double>& widths,
                   double depth,
                   const std::vector<std::string>& categories,
                   std::mt19937& rng) {
  OfficeFloor f;
  std::uniform_real_distribution<double> u(0, 1);
  const int n = static_cast<int>(widths.size());
  const int top = (n + 1) / 2;
  double xt = 0, xb = 0;
  std::vector<std::pair<double, double>> gaps_top, gaps_bottom;
  f.places.push_back({"C", "corridor", {0, -kCorridorHalfWidth}, {0, kCorridorHalfWidth}, -1});
  for (int i = 0; i < n; ++i) {
    const bool up = i < top;
    double& x = up ? xt : xb;
    SimPlace room;
    room.id = "R" + std::to_string(i + 1);
    room.category = categories[i];
    room.min = up ? Eigen::Vector2d(x, kCorridorHalfWidth)
                  : Eigen::Vector2d(x, -kCorridorHalfWidth - depth);
    room.max = up ? Eigen::Vector2d(x + widths[i], kCorridorHalfWidth + depth)
                  : Eigen::Vector2d(x + widths[i], -kCorridorHalfWidth);
    const double width = 0.8 + 0.2 * u(rng);
    const double cx = x + 0.9 + width / 2 + u(rng) * (widths[i] - 1.8 - width);
    const double y = up ? kCorridorHalfWidth : -kCorridorHalfWidth;
    SimDoor d;
    d.id = "D" + std::to_string(i + 1);
    d.a = Eigen::Vector2d(cx - width / 2, y);
    d.b = Eigen::Vector2d(cx + width / 2, y);
    d.width = width;
    d.between[0] = 0;
    d.between[1] = i + 1;
    (up ? gaps_top : gaps_bottom).emplace_back(d.a.x(), d.b.x());
    room.door = static_cast<int>(f.doors.size());
    f.doors.push_back(d);
    f.places.push_back(room);
    x += widths[i];
  }
  const double length = std::max(xt, xb);
  f.places[0].max.x() = length;
  AddWallWithGaps(&f.walls, 0, length, kCorridorHalfWidth, gaps_top);
  AddWallWithGaps(&f.walls, 0, length, -kCorridorHalfWidth, gaps_bottom);
  f.walls.push_back({{0, -kCorridorHalfWidth}, {0, kCorridorHalfWidth}});
  f.walls.push_back({{length, -kCorridorHalfWidth}, {length, kCorridorHalfWidth}});
  for (size_t i = 1; i < f.places.size(); ++i) {
    const SimPlace& r = f.places[i];
    const double yb = RoomSide(r) > 0 ? r.max.y() : r.min.y();
    const double yc = RoomSide(r) > 0 ? r.min.y() : r.max.y();
    f.walls.push_back({{r.min.x(), yb}, {r.max.x(), yb}});
    f.walls.push_back({{r.min.x(), yc}, {r.min.x(), yb}});
    f.walls.push_back({{r.max.x(), yc}, {r.max.x(), yb}});
  }
  return f;
}

void AddFootprints(OfficeFloor& f) {
  for (const SimObject& o : f.objects) {
    const TypeSpec& s = Spec(o.type);
    if (s.foot_x > 0) AddBox(&f.walls, o.position.head<2>(), s.foot_x, s.foot_y);
  }
}

std::string Num(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

}  // namespace

double CastRay(const std::vector<Segment2>& walls,
               const Eigen::Vector2d& origin,
               const Eigen::Vector2d& dir) {
  double best = std::numeric_limits<double>::infinity();
  for (const Segment2& w : walls) {
    const Eigen::Vector2d e = w.b - w.a;
    const double den = dir.x() * e.y() - dir.y() * e.x();
    if (std::abs(den) < 1e-12) continue;
    const Eigen::Vector2d ao = w.a - origin;
    const double t = (ao.x() * e.y() - ao.y() * e.x()) / den;
    const double u = (ao.x() * dir.y() - ao.y() * dir.x()) / den;
    if (t > 1e-9 && u >= 0 && u <= 1) best = std::min(best, t);
  }
  return best;
}

const std::map<std::string, std::map<std::string, double>>& SimOccurrence() {
  static const std::map<std::string, std::map<std::string, double>> occ = {{"office",
                                                                            {{"table", 0.95},
                                                                             {"chair", 0.9},
                                                                             {"shelf", 0.8},
                                                                             {"logitech", 0.7},
                                                                             {"book", 0.6},
                                                                             {"carton", 0.4},
                                                                             {"copier", 0.25},
                                                                             {"cartridge", 0.25},
                                                                             {"xerox", 0.2},
                                                                             {"mug", 0.3}}},
                                                                           {"printer_room",
                                                                            {{"copier", 0.95},
                                                                             {"xerox", 0.9},
                                                                             {"cartridge", 0.85},
                                                                             {"carton", 0.7},
                                                                             {"shelf", 0.6},
                                                                             {"table", 0.3},
                                                                             {"book", 0.2}}},
                                                                           {"kitchen",
                                                                            {{"mug", 0.95},
                                                                             {"tea", 0.9},
                                                                             {"table", 0.9},
                                                                             {"chair", 0.85},
                                                                             {"carton", 0.3},
                                                                             {"shelf", 0.3}}},
                                                                           {"corridor",
                                                                            {{"elrob", 0.8},
                                                                             {"book", 0.6},
                                                                             {"cartridge", 0.5},
                                                                             {"tea", 0.5},
                                                                             {"mug", 0.4},
                                                                             {"xerox", 0.3},
                                                                             {"carton", 0.3}}}};
  return occ;
}

const std::map<std::string, double>& SimRoomCategoryShare() {
  static const std::map<std::string, double> share = {
      {"office", 0.5}, {"printer_room", 0.25}, {"kitchen", 0.25}};
  return share;
}

OfficeFloor MakeOfficeFloor(unsigned seed, int rooms) {
  std::mt19937 rng(seed * 7919u + 17u);
  std::uniform_real_distribution<double> u(0, 1);
  const int n = rooms > 0 ? rooms : 5 + static_cast<int>(u(rng) * 4) % 4;
  std::vector<double> widths;
  std::vector<std::string> categories;
  static const char* kRoomCategories[] = {"office", "office", "printer_room", "kitchen"};
  for (int i = 0; i < n; ++i) {
    widths.push_back(3.8 + 1.2 * u(rng));
    categories.push_back(kRoomCategories[static_cast<int>(u(rng) * 4) % 4]);
  }
  OfficeFloor f = Layout(widths, 4.0 + u(rng), categories, rng);
  for (size_t pi = 0; pi < f.places.size(); ++pi) {
    std::vector<std::string> types;
    const auto& occurrence = SimOccurrence().at(f.places[pi].category);
    for (const auto& [type, p] : occurrence) {
      if (u(rng) < p) types.push_back(type);
    }
    // Rooms hold at least five objects: more of the category's movable kinds
    // (a second chair, another mug), drawn by their occurrence.
    for (int guard = 0; pi > 0 && types.size() < 5 && guard < 100; ++guard) {
      for (const auto& [type, p] : occurrence) {
        if (types.size() < 5 && Spec(type).movable && u(rng) < 0.5 * p) types.push_back(type);
      }
    }
    AddObjects(f, static_cast<int>(pi), types, rng);
  }
  AddFootprints(f);
  return f;
}

OfficeFloor MakePaperFloor() {
  std::mt19937 rng(2007);
  OfficeFloor f = Layout({4.5, 4.2, 4.4, 4.6}, 4.5, {"office", "office", "kitchen", "office"}, rng);
  f.places[1].id = "SV";
  AddObjects(f, 1, {"shelf", "copier", "carton", "table", "logitech", "cartridge"}, rng);
  AddObjects(f, 0, {"book", "cartridge", "elrob", "mug", "tea"}, rng);
  AddObjects(f, 2, {"table", "chair", "xerox", "book", "shelf", "logitech"}, rng);
  AddObjects(f, 3, {"table", "chair", "mug", "tea", "carton"}, rng);
  AddObjects(f, 4, {"table", "chair", "shelf", "copier", "book"}, rng);
  AddFootprints(f);
  return f;
}

PlaceConcepts LearnConcepts(unsigned first_seed, int floors) {
  PlaceConcepts c;
  for (int k = 0; k < floors; ++k) {
    const OfficeFloor f = MakeOfficeFloor(first_seed + k, 0);
    for (size_t pi = 0; pi < f.places.size(); ++pi) {
      std::set<std::string> types = {"door"};
      for (const SimObject& o : f.objects) {
        if (o.place == static_cast<int>(pi)) types.insert(o.type);
      }
      c.AddPlace(f.places[pi].category, types);
    }
  }
  return c;
}

namespace {

class Runner {
 public:
  Runner(const OfficeFloor& floor, const SimOptions& o, SimRun* run)
      : f_(floor), o_(o), run_(run), rng_(o.seed * 104729u + 3u), objects_(floor.objects) {
    for (const Segment2& w : f_.walls) {
      // Structural walls stop the camera; furniture outlines do not.
      bool furniture = false;
      for (const SimObject& ob : f_.objects) {
        const TypeSpec& s = Spec(ob.type);
        if (s.foot_x > 0 && (0.5 * (w.a + w.b) - ob.position.head<2>()).norm() <
                                0.5 * std::hypot(s.foot_x, s.foot_y) + 1e-6) {
          furniture = true;
        }
      }
      if (!furniture) structure_.push_back(w);
    }
    visited_.assign(f_.places.size(), false);
  }

  void Emit() {
    LaserScan scan;
    scan.timestamp = t_;
    scan.pose = pose_;
    scan.angle_min = -kPi / 2;
    scan.angle_increment = kPi / (o_.beams - 1);
    scan.max_range = kCarmenMaxRange;
    std::normal_distribution<double> noise(0, o_.range_sigma);
    const Eigen::Vector2d origin(pose_.x, pose_.y);
    for (int i = 0; i < o_.beams; ++i) {
      const double a = pose_.theta + scan.Bearing(i);
      const double r = CastRay(f_.walls, origin, Eigen::Vector2d(std::cos(a), std::sin(a)));
      scan.ranges.push_back(static_cast<float>(r < 30 ? r + noise(rng_) : 81.91));
    }
    run_->scans.push_back(std::move(scan));
    Detect();
    TrackVisit();
    t_ += o_.scan_period;
  }

  void Detect() {
    std::uniform_real_distribution<double> u(0, 1);
    const Eigen::Isometry3d camera_T_robot = run_->mount.inverse();
    const double c = std::cos(pose_.theta), s = std::sin(pose_.theta);
    const Eigen::Vector2d cam(pose_.x + 0.1 * c, pose_.y + 0.1 * s);
    // The recogniser reports the objects of the place the robot is in (what
    // it sees through a door belongs to the next place).
    const int here = PlaceAt(Eigen::Vector2d(pose_.x, pose_.y));
    for (const SimObject& ob : objects_) {
      if (ob.place != here) continue;
      const Eigen::Vector2d v = ob.position.head<2>() - cam;
      const double dist = v.norm();
      if (dist < 0.5 || dist > o_.camera_range) continue;
      if (std::abs(WrapAngle(std::atan2(v.y(), v.x()) - pose_.theta)) >
          o_.camera_half_fov_deg * kPi / 180) {
        continue;
      }
      if (CastRay(structure_, cam, v / dist) < dist - 0.05) continue;
      if (u(rng_) > o_.detection_probability) continue;
      // The true point in the robot frame, then the optical frame.
      const Eigen::Vector3d d3 = ob.position - Eigen::Vector3d(pose_.x, pose_.y, 0);
      const Eigen::Vector3d robot(c * d3.x() + s * d3.y(), -s * d3.x() + c * d3.y(), d3.z());
      const Eigen::Vector3d pc = camera_T_robot * robot;
      if (pc.z() < 0.3) continue;
      ObjectDetection det;
      det.timestamp = t_;
      det.type = ob.type;
      det.covariance = StereoPointCovariance(pc, 500, 0.12, 0.5);
      const Eigen::Matrix3d L = det.covariance.llt().matrixL();
      std::normal_distribution<double> n(0, 1);
      det.p_camera = pc + L * Eigen::Vector3d(n(rng_), n(rng_), n(rng_));
      det.existence = 0.7 + 0.27 * u(rng_);
      det.truth_id = ob.id;
      run_->detections.push_back(det);
    }
  }

  int PlaceAt(const Eigen::Vector2d& p) const {
    for (size_t i = 1; i < f_.places.size(); ++i) {
      const SimPlace& r = f_.places[i];
      if (p.x() > r.min.x() && p.x() < r.max.x() && p.y() > r.min.y() && p.y() < r.max.y()) {
        return static_cast<int>(i);
      }
    }
    return 0;
  }

  void TrackVisit() {
    const int place = PlaceAt(Eigen::Vector2d(pose_.x, pose_.y));
    if (!run_->visits.empty() && run_->visits.back().place == place) {
      run_->visits.back().t_end = t_;
      return;
    }
    SimVisit v;
    v.place = place;
    v.t_begin = v.t_end = t_;
    v.pass = pass_;
    v.first = !visited_[place];
    visited_[place] = true;
    run_->visits.push_back(v);
  }

  void TurnTo(double heading) {
    const double step = o_.turn_step_deg * kPi / 180;
    while (true) {
      const double d = WrapAngle(heading - pose_.theta);
      if (std::abs(d) <= step) {
        pose_.theta = WrapAngle(heading);
        Emit();
        return;
      }
      pose_.theta = WrapAngle(pose_.theta + (d > 0 ? step : -step));
      Emit();
    }
  }

  void Spin() {
    const int steps = static_cast<int>(std::ceil(360.0 / o_.turn_step_deg));
    for (int k = 0; k < steps; ++k) {
      pose_.theta = WrapAngle(pose_.theta + 2 * kPi / steps);
      Emit();
    }
  }

  void DriveTo(const Eigen::Vector2d& goal) {
    Eigen::Vector2d p(pose_.x, pose_.y);
    const Eigen::Vector2d v = goal - p;
    if (v.norm() < 1e-6) return;
    TurnTo(std::atan2(v.y(), v.x()));
    const int steps = std::max(1, static_cast<int>(std::ceil(v.norm() / o_.step)));
    for (int k = 1; k <= steps; ++k) {
      const Eigen::Vector2d q = p + v * (static_cast<double>(k) / steps);
      pose_.x = q.x();
      pose_.y = q.y();
      Emit();
    }
  }

  void VisitRoom(int pi) {
    const SimPlace& r = f_.places[pi];
    const SimDoor& d = f_.doors[r.door];
    const Eigen::Vector2d door = 0.5 * (d.a + d.b);
    const double side = RoomSide(r);
    DriveTo(Eigen::Vector2d(door.x(), 0));
    DriveTo(door + Eigen::Vector2d(0, side * 0.8));
    DriveTo(RoomCentre(r));
    Spin();
    DriveTo(door + Eigen::Vector2d(0, side * 0.8));
    DriveTo(Eigen::Vector2d(door.x(), 0));
  }

  void Run() {
    const SimPlace& c = f_.places[0];
    pose_ = {c.min.x() + 0.6, 0, 0};
    std::vector<int> rooms;
    for (size_t i = 1; i < f_.places.size(); ++i) rooms.push_back(static_cast<int>(i));
    std::sort(rooms.begin(), rooms.end(), [&](int a, int b) {
      return f_.doors[f_.places[a].door].a.x() < f_.doors[f_.places[b].door].a.x();
    });
    std::vector<int> shuffled = rooms;
    std::shuffle(shuffled.begin(), shuffled.end(), rng_);
    std::set<int> novel(shuffled.begin(),
                        shuffled.begin() + std::min<size_t>(shuffled.size(), o_.novel_rooms));
    if (!o_.second_pass) novel.clear();
    pass_ = 1;
    Emit();
    for (int pi : rooms) {
      if (!novel.count(pi)) VisitRoom(pi);
    }
    DriveTo(Eigen::Vector2d(c.max.x() - 0.6, 0));
    if (o_.second_pass) {
      MoveObjects();
      pass_ = 2;
      for (auto it = rooms.rbegin(); it != rooms.rend(); ++it) VisitRoom(*it);
      DriveTo(Eigen::Vector2d(c.min.x() + 0.6, 0));
    }
    run_->objects_second_pass = objects_;
  }

  void MoveObjects() {
    for (size_t pi = 1; pi < f_.places.size(); ++pi) {
      std::vector<int> movable;
      for (size_t k = 0; k < objects_.size(); ++k) {
        if (objects_[k].place == static_cast<int>(pi) && objects_[k].movable) {
          movable.push_back(static_cast<int>(k));
        }
      }
      std::shuffle(movable.begin(), movable.end(), rng_);
      for (int m = 0; m < std::min<int>(o_.moved_per_room, movable.size()); ++m) {
        SimObject& ob = objects_[movable[m]];
        std::vector<SimObject> others;
        for (const SimObject& x : objects_) {
          if (x.id != ob.id) others.push_back(x);
        }
        // Far enough from where it was to count as moved.
        for (int attempt = 0; attempt < 20; ++attempt) {
          const Eigen::Vector3d p = PlaceObject(f_, static_cast<int>(pi), ob.type, others, rng_);
          if ((p - ob.position).head<2>().norm() > 1.0) {
            ob.position = p;
            break;
          }
        }
      }
    }
  }

 private:
  const OfficeFloor& f_;
  const SimOptions& o_;
  SimRun* run_;
  std::mt19937 rng_;
  std::vector<SimObject> objects_;
  std::vector<Segment2> structure_;
  std::vector<bool> visited_;
  Pose2 pose_;
  double t_ = 0;
  int pass_ = 1;
};

}  // namespace

SimRun SimulateRun(const OfficeFloor& floor, const SimOptions& options) {
  SimRun run;
  run.floor = floor;
  run.mount = DefaultCameraMount();
  Runner(run.floor, options, &run).Run();
  return run;
}

Status WriteRun(const SimRun& run, const PlaceConcepts& concepts, const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return IOError(dir + ": cannot create the output folder (" + ec.message() + ")");
  auto open = [&](const std::string& name, std::ofstream* out) -> Status {
    out->open(std::filesystem::path(dir) / name);
    if (!*out) return IOError(dir + "/" + name + ": cannot write; check the folder's permissions");
    return Status::Ok();
  };
  {
    std::ofstream log;
    SOMKB_RETURN_IF_ERROR(open("log.carmen", &log));
    log << "# somkb cogmap simulate: CARMEN log, FLASER lines with the true pose\n";
    for (const LaserScan& s : run.scans) log << FormatFlaser(s) << '\n';
    if (!log) return IOError(dir + "/log.carmen: write failed (disk full?)");
  }
  {
    std::ofstream det;
    SOMKB_RETURN_IF_ERROR(open("detections.txt", &det));
    det << "# somkb cogmap detections: camera optical frame (x right, y down, z forward), m\n"
        << "# DETECTION t type x y z cxx cxy cxz cyy cyz czz existence truth_id\n";
    const Eigen::Quaterniond q(run.mount.linear());
    const Eigen::Vector3d t = run.mount.translation();
    det << "MOUNT " << Num(t.x()) << ' ' << Num(t.y()) << ' ' << Num(t.z()) << ' ' << Num(q.w())
        << ' ' << Num(q.x()) << ' ' << Num(q.y()) << ' ' << Num(q.z()) << '\n';
    det.precision(9);
    for (const ObjectDetection& d : run.detections) {
      const Eigen::Matrix3d& P = d.covariance;
      det << "DETECTION " << d.timestamp << ' ' << d.type << ' ' << d.p_camera.x() << ' '
          << d.p_camera.y() << ' ' << d.p_camera.z() << ' ' << P(0, 0) << ' ' << P(0, 1) << ' '
          << P(0, 2) << ' ' << P(1, 1) << ' ' << P(1, 2) << ' ' << P(2, 2) << ' ' << d.existence
          << ' ' << d.truth_id << '\n';
    }
  }
  {
    std::ofstream c;
    SOMKB_RETURN_IF_ERROR(open("concepts.txt", &c));
    c << concepts.Serialize();
  }
  std::ofstream js;
  SOMKB_RETURN_IF_ERROR(open("truth.json", &js));
  const OfficeFloor& f = run.floor;
  js << "{\n  \"places\": [";
  for (size_t i = 0; i < f.places.size(); ++i) {
    const SimPlace& p = f.places[i];
    js << (i ? ",\n    " : "\n    ") << "{\"id\": \"" << p.id << "\", \"category\": \""
       << p.category << "\", \"min\": [" << Num(p.min.x()) << ", " << Num(p.min.y())
       << "], \"max\": [" << Num(p.max.x()) << ", " << Num(p.max.y()) << "]}";
  }
  js << "\n  ],\n  \"doors\": [";
  for (size_t i = 0; i < f.doors.size(); ++i) {
    const SimDoor& d = f.doors[i];
    const Eigen::Vector2d c = 0.5 * (d.a + d.b);
    js << (i ? ",\n    " : "\n    ") << "{\"id\": \"" << d.id << "\", \"between\": [\""
       << f.places[d.between[0]].id << "\", \"" << f.places[d.between[1]].id
       << "\"], \"position\": [" << Num(c.x()) << ", " << Num(c.y())
       << "], \"width\": " << Num(d.width) << ", \"ends\": [[" << Num(d.a.x()) << ", "
       << Num(d.a.y()) << "], [" << Num(d.b.x()) << ", " << Num(d.b.y()) << "]]}";
  }
  js << "\n  ],\n  \"objects\": [";
  for (size_t i = 0; i < f.objects.size(); ++i) {
    const SimObject& o = f.objects[i];
    const SimObject& o2 =
        run.objects_second_pass.size() == f.objects.size() ? run.objects_second_pass[i] : o;
    js << (i ? ",\n    " : "\n    ") << "{\"id\": " << o.id << ", \"type\": \"" << o.type
       << "\", \"place\": \"" << f.places[o.place].id << "\", \"position\": ["
       << Num(o.position.x()) << ", " << Num(o.position.y()) << ", " << Num(o.position.z())
       << "], \"moved_to\": [" << Num(o2.position.x()) << ", " << Num(o2.position.y()) << ", "
       << Num(o2.position.z()) << "]}";
  }
  js << "\n  ],\n  \"visits\": [";
  for (size_t i = 0; i < run.visits.size(); ++i) {
    const SimVisit& v = run.visits[i];
    js << (i ? ",\n    " : "\n    ") << "{\"place\": \"" << f.places[v.place].id
       << "\", \"t_begin\": " << Num(v.t_begin) << ", \"t_end\": " << Num(v.t_end)
       << ", \"pass\": " << v.pass << ", \"first\": " << (v.first ? "true" : "false") << "}";
  }
  js << "\n  ]\n}\n";
  if (!js) return IOError(dir + "/truth.json: write failed (disk full?)");
  return Status::Ok();
}

Result<std::vector<ObjectDetection>> ReadDetections(const std::string& path,
                                                    Eigen::Isometry3d* mount) {
  std::ifstream in(path);
  if (!in) return IOError(path + ": cannot open the detections file; check the path");
  *mount = DefaultCameraMount();
  std::vector<ObjectDetection> out;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream s(line);
    std::string kind;
    s >> kind;
    const std::string where = path + ":" + std::to_string(line_no);
    if (kind == "MOUNT") {
      double t[3], q[4];
      if (!(s >> t[0] >> t[1] >> t[2] >> q[0] >> q[1] >> q[2] >> q[3])) {
        return InvalidArgumentError(where + ": MOUNT needs tx ty tz qw qx qy qz");
      }
      mount->setIdentity();
      mount->linear() = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
      mount->translation() = Eigen::Vector3d(t[0], t[1], t[2]);
    } else if (kind == "DETECTION") {
      ObjectDetection d;
      double c[6];
      if (!(s >> d.timestamp >> d.type >> d.p_camera.x() >> d.p_camera.y() >> d.p_camera.z() >>
            c[0] >> c[1] >> c[2] >> c[3] >> c[4] >> c[5] >> d.existence)) {
        return InvalidArgumentError(where +
                                    ": DETECTION needs t type x y z cxx cxy cxz cyy cyz "
                                    "czz existence [truth_id]");
      }
      if (!(s >> d.truth_id)) d.truth_id = -1;
      d.covariance << c[0], c[1], c[2], c[1], c[3], c[4], c[2], c[4], c[5];
      if (d.existence <= 0 || d.existence > 1 || d.covariance.determinant() <= 0) {
        return InvalidArgumentError(where +
                                    ": existence must be in (0, 1] and the covariance "
                                    "positive definite");
      }
      out.push_back(d);
    } else {
      return InvalidArgumentError(where + ": unknown line '" + kind +
                                  "'; expected MOUNT or DETECTION");
    }
  }
  return out;
}

int MostOverlappingVisit(const SimRun& run, double t_begin, double t_end) {
  int best = -1;
  double best_overlap = 0;
  for (size_t i = 0; i < run.visits.size(); ++i) {
    const double overlap =
        std::min(t_end, run.visits[i].t_end) - std::max(t_begin, run.visits[i].t_begin);
    if (overlap > best_overlap) {
      best_overlap = overlap;
      best = static_cast<int>(i);
    }
  }
  return best;
}

}  // namespace somkb::cogmap
