// SPDX-License-Identifier: BSD-3-Clause
//
// The procedural kitchen: a fridge, then a run of base units (cupboards,
// drawer stacks, a sink cupboard, an oven, a dishwasher) under a counter
// top, wall cupboards above, a table in the room, and items on and inside
// things. Sizes follow common European kitchen dimensions: 60 cm deep base
// units, 86-90 cm counter, wall units from 1.45 m, bar handles 10-30 cm.
#include "somkb/sim/kitchen_model.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "sim/random.h"

namespace somkb::sim {
namespace {

using Eigen::Vector3d;
using Eigen::Vector3f;
using internal::Rng;

constexpr double kPi = 3.14159265358979323846;
constexpr double kBoard = 0.018;  // carcass board thickness
constexpr double kGap = 0.003;    // gap around fronts
constexpr double kPlinth = 0.10;
constexpr double kCarcassTop = 0.86;
constexpr double kCarcassDepth = 0.56;
constexpr double kFrontThickness = 0.02;
constexpr double kCounterTop = 0.90;
constexpr double kCounterDepth = 0.62;
constexpr double kWallBottom = 1.45;
constexpr double kWallTop = 2.15;
constexpr double kWallDepth = 0.35;
constexpr double kFridgeX0 = 0.05;
constexpr double kFridgeX1 = 0.70;
constexpr double kFridgeDepth = 0.64;
constexpr double kFridgeHeight = 1.85;

Material Mat(float r,
             float g,
             float b,
             SurfacePattern p = SurfacePattern::kPlain,
             float scale = 0.15f,
             bool specular = false) {
  Material m;
  m.albedo = Vector3f(r, g, b);
  m.pattern = p;
  m.pattern_scale = scale;
  m.specular = specular;
  return m;
}

// The look of one kitchen, drawn from the seed.
struct Style {
  Material front;
  Material carcass;
  Material interior;
  Material counter;
  Material floor;
  Material splashback;
  Material paint;
  Material ceiling;
  Material appliance;
  Material dark;
  Material glass;
  Material steel;    // brushed, diffuse: sinks
  Material chrome;   // polished, specular
  Material plastic;  // handle plastic
  Material table;
  double specular_handle_share = 0.5;
  double knob_share = 0.3;
};

Style DrawStyle(Rng& rng) {
  Style s;
  switch (rng.Index(4)) {
    case 0:
      s.front = Mat(0.72f, 0.52f, 0.32f, SurfacePattern::kWoodGrain, 0.012f);
      break;
    case 1:
      s.front = Mat(0.92f, 0.92f, 0.89f);
      break;
    case 2:
      s.front = Mat(0.35f, 0.45f, 0.56f);
      break;
    default:
      s.front = Mat(0.62f, 0.20f, 0.16f);
      break;
  }
  s.carcass = s.front;
  s.carcass.albedo *= 0.9f;
  s.interior = Mat(0.86f, 0.84f, 0.78f);
  s.counter = rng.Chance(0.5) ? Mat(0.26f, 0.26f, 0.28f)
                              : Mat(0.58f, 0.40f, 0.24f, SurfacePattern::kWoodGrain, 0.01f);
  s.floor = Mat(0.74f, 0.70f, 0.62f, SurfacePattern::kTiles, 0.30f);
  s.splashback = Mat(0.88f, 0.90f, 0.90f, SurfacePattern::kTiles, 0.15f);
  s.paint = Mat(0.85f, 0.82f, 0.76f);
  s.ceiling = Mat(0.95f, 0.95f, 0.95f);
  s.appliance = rng.Chance(0.5) ? Mat(0.93f, 0.93f, 0.93f)
                                : Mat(0.70f, 0.70f, 0.72f, SurfacePattern::kBrushedMetal, 0.01f);
  s.dark = Mat(0.10f, 0.10f, 0.11f);
  s.glass = Mat(0.06f, 0.06f, 0.08f);
  s.steel = Mat(0.62f, 0.62f, 0.64f, SurfacePattern::kBrushedMetal, 0.01f);
  s.chrome = Mat(0.78f, 0.78f, 0.80f, SurfacePattern::kPlain, 0.15f, true);
  s.plastic = rng.Chance(0.5) ? Mat(0.12f, 0.12f, 0.12f) : Mat(0.55f, 0.55f, 0.57f);
  s.table = Mat(0.66f, 0.47f, 0.30f, SurfacePattern::kWoodGrain, 0.014f);
  s.specular_handle_share = rng.Uniform(0.3, 0.7);
  s.knob_share = rng.Uniform(0.1, 0.4);
  return s;
}

// An axis-aligned region where an item may stand.
struct Shelf {
  int parent;                                             // object the items rest on or in
  double x0, x1, y0, y1;                                  // footprint
  double z;                                               // support height
  double clearance;                                       // free height above it
  std::vector<std::pair<Eigen::Vector2d, double>> taken;  // discs already used
};

class Builder {
 public:
  Builder(const KitchenOptions& options)
      : rng_(internal::Mix64(options.seed ^ 0x6B69746368656E31ull)) {
    k_.options = options;
    style_ = DrawStyle(rng_);
  }

  Result<Kitchen> Build();

 private:
  int AddObject(const std::string& klass, int parent) {
    KitchenObject o;
    o.id = klass + std::to_string(++counter_);
    o.klass = klass;
    o.parent = parent;
    k_.objects.push_back(o);
    int index = static_cast<int>(k_.objects.size()) - 1;
    if (parent >= 0) k_.objects[parent].parts.push_back(index);
    return index;
  }
  void Box(int object, const Vector3d& lo, const Vector3d& hi, const Material& m) {
    Primitive p;
    p.shape = PrimitiveShape::kBox;
    p.pose = Eigen::Isometry3d::Identity();
    p.pose.translation() = 0.5 * (lo + hi);
    p.half_extents = 0.5 * (hi - lo);
    p.material = m;
    p.object = object;
    k_.primitives.push_back(p);
  }
  // A cylinder standing on `base` (its bottom centre), axis world z.
  void Cylinder(int object, const Vector3d& base, double radius, double height, const Material& m) {
    Primitive p;
    p.shape = PrimitiveShape::kCylinder;
    p.pose = Eigen::Isometry3d::Identity();
    p.pose.translation() = base + Vector3d(0, 0, 0.5 * height);
    p.half_extents = Vector3d(radius, radius, 0.5 * height);
    p.material = m;
    p.object = object;
    k_.primitives.push_back(p);
  }
  int AddJoint(JointType type,
               int parent,
               int child,
               const Vector3d& axis,
               const Vector3d& origin,
               double lower,
               double upper) {
    Joint j;
    j.id = std::string(type == JointType::kRevolute    ? "HingedJoint"
                       : type == JointType::kPrismatic ? "PrismaticJoint"
                                                       : "FixedJoint") +
           std::to_string(++counter_);
    j.type = type;
    j.parent = parent;
    j.child = child;
    j.axis = axis.normalized();
    j.origin = origin;
    j.lower = lower;
    j.upper = upper;
    k_.joints.push_back(j);
    int index = static_cast<int>(k_.joints.size()) - 1;
    k_.objects[child].joint = index;
    return index;
  }

  // A hollow carcass: sides, bottom, optional top, back, in [lo, hi].
  void Carcass(
      int object, const Vector3d& lo, const Vector3d& hi, bool top, const Material& outer) {
    Box(object, lo, Vector3d(lo.x() + kBoard, hi.y(), hi.z()), outer);
    Box(object, Vector3d(hi.x() - kBoard, lo.y(), lo.z()), hi, outer);
    Box(object, Vector3d(lo.x() + kBoard, lo.y(), lo.z()),
        Vector3d(hi.x() - kBoard, hi.y(), lo.z() + kBoard), style_.interior);
    if (top) {
      Box(object, Vector3d(lo.x() + kBoard, lo.y(), hi.z() - kBoard),
          Vector3d(hi.x() - kBoard, hi.y(), hi.z()), style_.interior);
    }
    Box(object, Vector3d(lo.x() + kBoard, lo.y(), lo.z() + kBoard),
        Vector3d(hi.x() - kBoard, lo.y() + kBoard, hi.z() - (top ? kBoard : 0.0)), style_.interior);
  }

  // A handle on the front face (plane y = front_y, facing +y) of `part`,
  // centred at (x, z). Bars stand off 3 cm on two posts.
  int AddHandle(int part,
                double front_y,
                double x,
                double z,
                bool vertical,
                double length,
                bool force_bar = false) {
    int h = AddObject("Handle", part);
    Handle handle;
    handle.object = h;
    handle.attached_to = part;
    handle.kind =
        (!force_bar && rng_.Chance(style_.knob_share)) ? HandleKind::kKnob : HandleKind::kBar;
    handle.specular = rng_.Chance(style_.specular_handle_share);
    handle.vertical = handle.kind == HandleKind::kKnob ? true : vertical;
    const Material& m = handle.specular ? style_.chrome : style_.plastic;
    const double standoff = 0.03;
    if (handle.kind == HandleKind::kKnob) {
      // A knob: a short square post and a square cap, 3 cm across.
      Box(h, Vector3d(x - 0.007, front_y, z - 0.007),
          Vector3d(x + 0.007, front_y + 0.018, z + 0.007), m);
      Box(h, Vector3d(x - 0.015, front_y + 0.018, z - 0.015),
          Vector3d(x + 0.015, front_y + 0.03, z + 0.015), m);
    } else {
      const double half = 0.5 * length;
      const double post = 0.012;
      const double bar = 0.014;
      Vector3d along = vertical ? Vector3d::UnitZ() : Vector3d::UnitX();
      Vector3d across = vertical ? Vector3d::UnitX() : Vector3d::UnitZ();
      Vector3d c(x, front_y, z);
      Vector3d bar_lo = c - half * along - 0.5 * bar * across + Vector3d(0, standoff - bar, 0);
      Vector3d bar_hi = c + half * along + 0.5 * bar * across + Vector3d(0, standoff, 0);
      Box(h, bar_lo, bar_hi, m);
      for (double s : {-1.0, 1.0}) {
        Vector3d pc = c + s * (half - 0.02) * along;
        Box(h, pc - 0.5 * post * (along + across),
            pc + 0.5 * post * (along + across) + Vector3d(0, standoff - bar, 0), m);
      }
    }
    AddJoint(JointType::kFixed, part, h, Vector3d::UnitZ(), Vector3d(x, front_y, z), 0.0, 0.0);
    k_.handles.push_back(handle);
    return h;
  }

  // A door in [x0, x1] x [z0, z1] with its back face at y = y0, hinged on
  // the left or right vertical edge, or at the bottom (appliances).
  enum class Hinge { kLeft, kRight, kBottom };
  int AddDoor(int body,
              double x0,
              double x1,
              double z0,
              double z1,
              double y0,
              double thickness,
              Hinge hinge,
              const Material& m,
              double handle_z,
              double handle_length,
              bool handle_bar = false) {
    int door = AddObject("Door", body);
    Box(door, Vector3d(x0, y0, z0), Vector3d(x1, y0 + thickness, z1), m);
    double yf = y0 + thickness;
    switch (hinge) {
      case Hinge::kLeft:
        AddJoint(JointType::kRevolute, body, door, Vector3d::UnitZ(), Vector3d(x0, yf, z0), 0.0,
                 0.5 * kPi);
        AddHandle(door, yf, x1 - 0.04, handle_z, true, handle_length, handle_bar);
        break;
      case Hinge::kRight:
        AddJoint(JointType::kRevolute, body, door, -Vector3d::UnitZ(), Vector3d(x1, yf, z0), 0.0,
                 0.5 * kPi);
        AddHandle(door, yf, x0 + 0.04, handle_z, true, handle_length, handle_bar);
        break;
      case Hinge::kBottom:
        AddJoint(JointType::kRevolute, body, door, -Vector3d::UnitX(), Vector3d(x0, yf, z0), 0.0,
                 0.45 * kPi);
        AddHandle(door, yf, 0.5 * (x0 + x1), handle_z, false, handle_length, true);
        break;
    }
    return door;
  }

  double BarLength() { return std::round(rng_.Uniform(0.10, 0.30) * 100.0) / 100.0; }

  void BaseCupboard(double x0, double x1, bool sink);
  void DrawerStack(double x0, double x1);
  void Appliance(const std::string& klass, double x0, double x1, bool window);
  void Fridge();
  void WallCupboard(double x0, double x1);
  void CounterTop(double x0, double x1, double hole_x0, double hole_x1);
  void Room();
  void Table();
  void PlaceItems();
  void PlaceItem(Shelf& shelf, int kind);
  void Finish();

  Kitchen k_;
  Rng rng_;
  Style style_;
  int counter_ = 0;
  int counter_top_ = -1;
  std::vector<Shelf> counter_shelves_;
  std::vector<Shelf> inner_shelves_;
};

void Builder::BaseCupboard(double x0, double x1, bool sink) {
  int body = AddObject("Cupboard", -1);
  Box(body, Vector3d(x0, 0.0, 0.0), Vector3d(x1, kCarcassDepth - 0.06, kPlinth), style_.dark);
  Carcass(body, Vector3d(x0, 0.0, kPlinth), Vector3d(x1, kCarcassDepth, kCarcassTop), !sink,
          style_.carcass);
  double shelf_z = sink ? 0.36 : 0.48;
  Box(body, Vector3d(x0 + kBoard, kBoard, shelf_z),
      Vector3d(x1 - kBoard, kCarcassDepth - 0.03, shelf_z + kBoard), style_.interior);
  Hinge hinge = rng_.Chance(0.5) ? Hinge::kLeft : Hinge::kRight;
  double length = BarLength();
  double handle_z = kCarcassTop - kGap - 0.06 - 0.5 * length;
  AddDoor(body, x0 + kGap, x1 - kGap, kPlinth + kGap, kCarcassTop - kGap, kCarcassDepth,
          kFrontThickness, hinge, style_.front, handle_z, length);
  Shelf bottom{body,
               x0 + kBoard + 0.02,
               x1 - kBoard - 0.02,
               0.05,
               kCarcassDepth - 0.06,
               kPlinth + kBoard,
               shelf_z - kPlinth - kBoard - 0.01,
               {}};
  Shelf middle{body,
               x0 + kBoard + 0.02,
               x1 - kBoard - 0.02,
               0.05,
               kCarcassDepth - 0.06,
               shelf_z + kBoard,
               (sink ? 0.72 : kCarcassTop - kBoard) - shelf_z - kBoard - 0.01,
               {}};
  inner_shelves_.push_back(bottom);
  inner_shelves_.push_back(middle);
  if (sink) {
    // The basin hangs in the counter's hole; the faucet is polished chrome.
    int s = AddObject("Sink", body);
    double xc = 0.5 * (x0 + x1);
    double hx = std::min(0.22, 0.5 * (x1 - x0) - 0.06);
    double y0 = 0.12, y1 = 0.50, zb = 0.72;
    Box(s, Vector3d(xc - hx, y0, zb), Vector3d(xc + hx, y1, zb + 0.01), style_.steel);
    Box(s, Vector3d(xc - hx, y0, zb), Vector3d(xc - hx + 0.01, y1, kCounterTop - 0.005),
        style_.steel);
    Box(s, Vector3d(xc + hx - 0.01, y0, zb), Vector3d(xc + hx, y1, kCounterTop - 0.005),
        style_.steel);
    Box(s, Vector3d(xc - hx, y0, zb), Vector3d(xc + hx, y0 + 0.01, kCounterTop - 0.005),
        style_.steel);
    Box(s, Vector3d(xc - hx, y1 - 0.01, zb), Vector3d(xc + hx, y1, kCounterTop - 0.005),
        style_.steel);
    Cylinder(s, Vector3d(xc, 0.07, kCounterTop), 0.015, 0.25, style_.chrome);
    Box(s, Vector3d(xc - 0.012, 0.07, kCounterTop + 0.23),
        Vector3d(xc + 0.012, 0.22, kCounterTop + 0.25), style_.chrome);
  }
}

void Builder::DrawerStack(double x0, double x1) {
  int body = AddObject("Cupboard", -1);
  Box(body, Vector3d(x0, 0.0, 0.0), Vector3d(x1, kCarcassDepth - 0.06, kPlinth), style_.dark);
  Carcass(body, Vector3d(x0, 0.0, kPlinth), Vector3d(x1, kCarcassDepth, kCarcassTop), true,
          style_.carcass);
  const double splits[] = {kCarcassTop, kCarcassTop - 0.18, kCarcassTop - 0.45, kPlinth};
  for (int i = 0; i < 3; ++i) {
    double za = splits[i + 1], zb = splits[i];
    int drawer = AddObject("Drawer", body);
    const double fy = kCarcassDepth;
    Box(drawer, Vector3d(x0 + kGap, fy, za + kGap),
        Vector3d(x1 - kGap, fy + kFrontThickness, zb - kGap), style_.front);
    double ix0 = x0 + kBoard + 0.008, ix1 = x1 - kBoard - 0.008;
    double iz0 = za + 0.02, iz1 = zb - 0.03;
    Box(drawer, Vector3d(ix0, 0.06, iz0), Vector3d(ix1, fy, iz0 + 0.012), style_.interior);
    Box(drawer, Vector3d(ix0, 0.06, iz0), Vector3d(ix0 + 0.012, fy, iz1), style_.interior);
    Box(drawer, Vector3d(ix1 - 0.012, 0.06, iz0), Vector3d(ix1, fy, iz1), style_.interior);
    Box(drawer, Vector3d(ix0, 0.06, iz0), Vector3d(ix1, 0.072, iz1), style_.interior);
    AddJoint(JointType::kPrismatic, body, drawer, Vector3d::UnitY(),
             Vector3d(0.5 * (x0 + x1), fy, za), 0.0, 0.45);
    double hz = i == 0 ? 0.5 * (za + zb) : zb - 0.06;
    AddHandle(drawer, fy + kFrontThickness, 0.5 * (x0 + x1), hz, false,
              std::min(BarLength(), x1 - x0 - 0.12));
    inner_shelves_.push_back(
        Shelf{drawer, ix0 + 0.03, ix1 - 0.03, 0.10, fy - 0.04, iz0 + 0.012, iz1 - iz0 - 0.02, {}});
  }
}

void Builder::Appliance(const std::string& klass, double x0, double x1, bool window) {
  int body = AddObject(klass, -1);
  Box(body, Vector3d(x0, 0.0, 0.0), Vector3d(x1, kCarcassDepth - 0.06, kPlinth), style_.dark);
  Carcass(body, Vector3d(x0, 0.0, kPlinth), Vector3d(x1, kCarcassDepth, kCarcassTop), true,
          window ? style_.dark : style_.appliance);
  double door_top = kCarcassTop - kGap;
  if (window) {
    // Control panel above the oven door.
    door_top = kCarcassTop - 0.11;
    Box(body, Vector3d(x0 + kGap, kCarcassDepth, door_top + kGap),
        Vector3d(x1 - kGap, kCarcassDepth + kFrontThickness, kCarcassTop - kGap), style_.appliance);
  }
  const Material& face = window ? style_.appliance : style_.front;
  int door =
      AddDoor(body, x0 + kGap, x1 - kGap, kPlinth + kGap, door_top, kCarcassDepth, kFrontThickness,
              Hinge::kBottom, face, door_top - 0.05, std::min(x1 - x0 - 0.16, 0.30), true);
  if (window) {
    double yf = kCarcassDepth + kFrontThickness;
    Box(door, Vector3d(x0 + 0.08, yf, kPlinth + 0.12),
        Vector3d(x1 - 0.08, yf + 0.002, door_top - 0.12), style_.glass);
  }
}

void Builder::Fridge() {
  int body = AddObject("Refrigerator", -1);
  Carcass(body, Vector3d(kFridgeX0, 0.0, 0.0), Vector3d(kFridgeX1, kFridgeDepth, kFridgeHeight),
          true, style_.appliance);
  for (double z : {0.45, 0.90, 1.35}) {
    Box(body, Vector3d(kFridgeX0 + kBoard, kBoard, z),
        Vector3d(kFridgeX1 - kBoard, kFridgeDepth - 0.06, z + 0.01), style_.interior);
    inner_shelves_.push_back(Shelf{
        body, kFridgeX0 + 0.06, kFridgeX1 - 0.06, 0.08, kFridgeDepth - 0.10, z + 0.01, 0.40, {}});
  }
  AddDoor(body, kFridgeX0 + kGap, kFridgeX1 - kGap, 0.02, kFridgeHeight - kGap, kFridgeDepth, 0.04,
          Hinge::kLeft, style_.appliance, 1.20, 0.30, true);
}

void Builder::WallCupboard(double x0, double x1) {
  int body = AddObject("Cupboard", -1);
  Carcass(body, Vector3d(x0, 0.0, kWallBottom), Vector3d(x1, kWallDepth, kWallTop), true,
          style_.carcass);
  double shelf_z = 0.5 * (kWallBottom + kWallTop);
  Box(body, Vector3d(x0 + kBoard, kBoard, shelf_z),
      Vector3d(x1 - kBoard, kWallDepth - 0.02, shelf_z + kBoard), style_.interior);
  double length = BarLength();
  AddDoor(body, x0 + kGap, x1 - kGap, kWallBottom + kGap, kWallTop - kGap, kWallDepth,
          kFrontThickness, rng_.Chance(0.5) ? Hinge::kLeft : Hinge::kRight, style_.front,
          kWallBottom + 0.06 + 0.5 * length, length);
  inner_shelves_.push_back(Shelf{body,
                                 x0 + kBoard + 0.02,
                                 x1 - kBoard - 0.02,
                                 0.05,
                                 kWallDepth - 0.05,
                                 kWallBottom + kBoard,
                                 shelf_z - kWallBottom - kBoard - 0.01,
                                 {}});
  inner_shelves_.push_back(Shelf{body,
                                 x0 + kBoard + 0.02,
                                 x1 - kBoard - 0.02,
                                 0.05,
                                 kWallDepth - 0.05,
                                 shelf_z + kBoard,
                                 kWallTop - shelf_z - 2 * kBoard - 0.01,
                                 {}});
}

void Builder::CounterTop(double x0, double x1, double hole_x0, double hole_x1) {
  counter_top_ = AddObject("CounterTop", -1);
  const double z0 = kCounterTop - 0.04;
  if (hole_x1 <= hole_x0) {
    Box(counter_top_, Vector3d(x0, 0.0, z0), Vector3d(x1, kCounterDepth, kCounterTop),
        style_.counter);
    counter_shelves_.push_back(
        Shelf{counter_top_, x0 + 0.08, x1 - 0.08, 0.10, 0.50, kCounterTop, 1.0, {}});
    return;
  }
  const double hy0 = 0.12, hy1 = 0.50;
  Box(counter_top_, Vector3d(x0, 0.0, z0), Vector3d(hole_x0, kCounterDepth, kCounterTop),
      style_.counter);
  Box(counter_top_, Vector3d(hole_x1, 0.0, z0), Vector3d(x1, kCounterDepth, kCounterTop),
      style_.counter);
  Box(counter_top_, Vector3d(hole_x0, 0.0, z0), Vector3d(hole_x1, hy0, kCounterTop),
      style_.counter);
  Box(counter_top_, Vector3d(hole_x0, hy1, z0), Vector3d(hole_x1, kCounterDepth, kCounterTop),
      style_.counter);
  if (hole_x0 - x0 > 0.25)
    counter_shelves_.push_back(
        Shelf{counter_top_, x0 + 0.08, hole_x0 - 0.05, 0.10, 0.50, kCounterTop, 1.0, {}});
  if (x1 - hole_x1 > 0.25)
    counter_shelves_.push_back(
        Shelf{counter_top_, hole_x1 + 0.05, x1 - 0.08, 0.10, 0.50, kCounterTop, 1.0, {}});
}

void Builder::Room() {
  const Vector3d& r = k_.room_size;
  const double t = 0.1;
  int floor = AddObject("FloorInAConstruction", -1);
  Box(floor, Vector3d(-t, -t, -0.05), Vector3d(r.x() + t, r.y() + t, 0.0), style_.floor);
  int ceiling = AddObject("CeilingInAConstruction", -1);
  Box(ceiling, Vector3d(-t, -t, r.z()), Vector3d(r.x() + t, r.y() + t, r.z() + 0.05),
      style_.ceiling);
  int back = AddObject("WallOfAConstruction", -1);
  Box(back, Vector3d(-t, -t, 0.0), Vector3d(r.x() + t, 0.0, r.z()), style_.splashback);
  int front = AddObject("WallOfAConstruction", -1);
  Box(front, Vector3d(-t, r.y(), 0.0), Vector3d(r.x() + t, r.y() + t, r.z()), style_.paint);
  int left = AddObject("WallOfAConstruction", -1);
  Box(left, Vector3d(-t, 0.0, 0.0), Vector3d(0.0, r.y(), r.z()), style_.paint);
  int right = AddObject("WallOfAConstruction", -1);
  Box(right, Vector3d(r.x(), 0.0, 0.0), Vector3d(r.x() + t, r.y(), r.z()), style_.paint);
}

void Builder::Table() {
  int table = AddObject("KitchenTable", -1);
  const Vector3d c(0.5 * (k_.run_begin_x + k_.run_end_x), k_.room_size.y() - 0.95, 0.0);
  const double hx = 0.6, hy = 0.4, top = 0.76;
  Box(table, Vector3d(c.x() - hx, c.y() - hy, top - 0.04), Vector3d(c.x() + hx, c.y() + hy, top),
      style_.table);
  for (double sx : {-1.0, 1.0}) {
    for (double sy : {-1.0, 1.0}) {
      Vector3d leg(c.x() + sx * (hx - 0.06), c.y() + sy * (hy - 0.06), 0.0);
      Box(table, leg - Vector3d(0.025, 0.025, 0.0), leg + Vector3d(0.025, 0.025, top - 0.04),
          style_.table);
    }
  }
  counter_shelves_.push_back(Shelf{
      table, c.x() - hx + 0.1, c.x() + hx - 0.1, c.y() - hy + 0.1, c.y() + hy - 0.1, top, 1.0, {}});
}

// kind: 0 cup, 1 plate, 2 bottle.
void Builder::PlaceItem(Shelf& shelf, int kind) {
  static const char* kClass[] = {"Cup", "DinnerPlate", "Bottle"};
  const double radius[] = {0.04, 0.11, 0.035};
  const double height[] = {0.095, 0.02, 0.27};
  if (height[kind] > shelf.clearance) kind = height[0] <= shelf.clearance ? 0 : 1;
  if (height[kind] > shelf.clearance) return;
  double r = radius[kind];
  if (shelf.x1 - shelf.x0 < 2 * r || shelf.y1 - shelf.y0 < 2 * r) return;
  for (int attempt = 0; attempt < 12; ++attempt) {
    Eigen::Vector2d p(rng_.Uniform(shelf.x0 + r, shelf.x1 - r),
                      rng_.Uniform(shelf.y0 + r, shelf.y1 - r));
    bool free = true;
    for (const auto& [q, qr] : shelf.taken) free = free && (p - q).norm() > r + qr + 0.01;
    if (!free) continue;
    shelf.taken.emplace_back(p, r);
    int item = AddObject(kClass[kind], shelf.parent);
    Vector3d base(p.x(), p.y(), shelf.z);
    static const Vector3f kColours[] = {{0.80f, 0.15f, 0.12f},
                                        {0.15f, 0.35f, 0.75f},
                                        {0.95f, 0.80f, 0.20f},
                                        {0.20f, 0.60f, 0.30f},
                                        {0.95f, 0.95f, 0.92f}};
    if (kind == 0) {
      Cylinder(item, base, r, height[0], Mat(0, 0, 0));
      k_.primitives.back().material.albedo = kColours[rng_.Index(5)];
    } else if (kind == 1) {
      Cylinder(item, base, r, height[1], Mat(0.95f, 0.95f, 0.93f));
    } else {
      Material glass = rng_.Chance(0.5) ? Mat(0.15f, 0.45f, 0.20f) : Mat(0.45f, 0.25f, 0.10f);
      Cylinder(item, base, r, 0.19, glass);
      Cylinder(item, base + Vector3d(0, 0, 0.19), 0.014, 0.08, glass);
    }
    return;
  }
}

void Builder::PlaceItems() {
  int budget = k_.options.items;
  bool fixed_budget = budget >= 0;
  auto place = [&](Shelf& s, int count) {
    for (int i = 0; i < count; ++i) {
      if (fixed_budget && budget <= 0) return;
      PlaceItem(s, rng_.Index(3));
      --budget;
    }
  };
  for (Shelf& s : counter_shelves_) place(s, 2 + rng_.Index(2));
  for (Shelf& s : inner_shelves_) place(s, rng_.Index(3));
}

void Builder::Finish() {
  const int n = static_cast<int>(k_.objects.size());
  std::vector<Eigen::AlignedBox3d> boxes(n);
  for (const Primitive& p : k_.primitives) {
    const Vector3d c = p.pose.translation();
    const Vector3d h = p.half_extents;
    boxes[p.object].extend(c - h);
    boxes[p.object].extend(c + h);
  }
  for (int i = 0; i < n; ++i) {
    KitchenObject& o = k_.objects[i];
    o.pose = Eigen::Isometry3d::Identity();
    if (boxes[i].isEmpty()) continue;
    o.pose.translation() = boxes[i].center();
    o.dimensions = boxes[i].sizes();
  }
  // At least one specular and one diffuse handle, so both detectors have work.
  bool any_specular = false, any_diffuse = false;
  for (const Handle& h : k_.handles) (h.specular ? any_specular : any_diffuse) = true;
  auto set_handle = [&](Handle& h, bool specular) {
    h.specular = specular;
    for (Primitive& p : k_.primitives)
      if (p.object == h.object) p.material = specular ? style_.chrome : style_.plastic;
  };
  if (!any_specular && !k_.handles.empty()) set_handle(k_.handles.front(), true);
  if (!any_diffuse && k_.handles.size() > 1) set_handle(k_.handles.back(), false);
}

Result<Kitchen> Builder::Build() {
  const KitchenOptions& o = k_.options;
  // The run: the fridge, then the base units in a seeded order.
  enum Unit { kCupboard, kDrawers, kSinkUnit, kOven, kDishwasher };
  std::vector<Unit> units;
  for (int i = 0; i < o.cabinets; ++i) units.push_back(rng_.Chance(0.35) ? kDrawers : kCupboard);
  int sink = rng_.Index(o.cabinets);
  units[sink] = kSinkUnit;
  units.insert(units.begin() + sink + 1, kDishwasher);
  units.insert(units.begin() + rng_.Index(static_cast<int>(units.size()) + 1), kOven);
  std::vector<double> widths;
  double run = 0.0;
  for (Unit u : units) {
    double w = (u == kCupboard || u == kDrawers) ? 0.4 + 0.1 * rng_.Index(3) : 0.6;
    widths.push_back(w);
    run += w;
  }
  const double x_start = kFridgeX1 + 0.02;
  const double needed = x_start + run + 0.8;
  double width = o.room_width > 0 ? o.room_width : std::max(3.0, needed);
  if (width < needed) {
    return InvalidArgumentError("room_width " + std::to_string(o.room_width) +
                                " m is too small for " + std::to_string(o.cabinets) +
                                " cabinets (the run needs " + std::to_string(needed) +
                                " m); raise --room-width or lower --cabinets");
  }
  if (o.room_depth < 3.0) {
    return InvalidArgumentError(
        "room_depth " + std::to_string(o.room_depth) +
        " m leaves no room for the camera and the table; use --room-depth >= 3");
  }
  if (o.room_height < kWallTop + 0.2) {
    return InvalidArgumentError("room_height " + std::to_string(o.room_height) +
                                " m is below the wall cupboards; use --room-height >= 2.35");
  }
  k_.room_size = Vector3d(width, o.room_depth, o.room_height);
  k_.run_begin_x = kFridgeX0;
  k_.run_end_x = x_start + run;
  k_.front_y = kCarcassDepth + kFrontThickness;
  k_.counter_height = kCounterTop;
  k_.light = Vector3d(0.5 * width, 0.45 * o.room_depth, o.room_height - 0.1);

  Room();
  Fridge();
  double x = x_start;
  double hole0 = 0.0, hole1 = 0.0;
  std::vector<std::pair<double, double>> wall_slots;
  for (size_t i = 0; i < units.size(); ++i) {
    double x1 = x + widths[i];
    switch (units[i]) {
      case kCupboard:
        BaseCupboard(x, x1, false);
        break;
      case kDrawers:
        DrawerStack(x, x1);
        break;
      case kSinkUnit: {
        BaseCupboard(x, x1, true);
        double xc = 0.5 * (x + x1), hx = std::min(0.22, 0.5 * widths[i] - 0.06);
        hole0 = xc - hx;
        hole1 = xc + hx;
        break;
      }
      case kOven:
        Appliance("Oven", x, x1, true);
        break;
      case kDishwasher:
        Appliance("Dishwasher", x, x1, false);
        break;
    }
    if (units[i] != kOven) wall_slots.emplace_back(x, x1);
    x = x1;
  }
  CounterTop(x_start, x, hole0, hole1);
  int walls = o.wall_cabinets < 0
                  ? static_cast<int>(wall_slots.size())
                  : std::min<int>(o.wall_cabinets, static_cast<int>(wall_slots.size()));
  for (int i = 0; i < walls; ++i) WallCupboard(wall_slots[i].first, wall_slots[i].second);
  Table();
  PlaceItems();
  Finish();
  return std::move(k_);
}

}  // namespace

Status KitchenOptions::Validate() const {
  if (cabinets < 1 || cabinets > 20) {
    return InvalidArgumentError(
        "cabinets = " + std::to_string(cabinets) +
        ": a kitchen needs 1 to 20 base cabinet units; pass --cabinets 1..20");
  }
  if (wall_cabinets < -1) {
    return InvalidArgumentError(
        "wall_cabinets = " + std::to_string(wall_cabinets) +
        " is negative; pass --wall-cabinets 0.. or omit it for one per base unit");
  }
  if (!(room_width >= 0.0) || !std::isfinite(room_width)) {
    return InvalidArgumentError("room_width = " + std::to_string(room_width) +
                                " m is negative; pass a positive --room-width or 0 to fit the run");
  }
  if (!(room_depth > 0.0) || !std::isfinite(room_depth)) {
    return InvalidArgumentError("room_depth = " + std::to_string(room_depth) +
                                " m must be positive; pass --room-depth 3..10");
  }
  if (!(room_height > 0.0) || !std::isfinite(room_height)) {
    return InvalidArgumentError("room_height = " + std::to_string(room_height) +
                                " m must be positive; pass --room-height 2.35..5");
  }
  if (room_width > 30.0 || room_depth > 30.0 || room_height > 10.0) {
    return InvalidArgumentError(
        "the room is larger than 30 x 30 x 10 m; the Kinect sees 4.5 m, use a smaller room");
  }
  if (items < -1) {
    return InvalidArgumentError("items = " + std::to_string(items) +
                                " is negative; pass --items 0.. or omit it for a few per surface");
  }
  return Status::Ok();
}

const char* JointTypeName(JointType type) {
  switch (type) {
    case JointType::kRevolute:
      return "revolute";
    case JointType::kPrismatic:
      return "prismatic";
    case JointType::kFixed:
      return "fixed";
  }
  return "fixed";
}

Eigen::Isometry3d Kitchen::Motion(int object, const std::vector<double>& q) const {
  Eigen::Isometry3d m = Eigen::Isometry3d::Identity();
  for (int o = object; o >= 0; o = objects[o].parent) {
    int j = objects[o].joint;
    if (j < 0) continue;
    double v = j < static_cast<int>(q.size()) ? q[j] : 0.0;
    const Joint& joint = joints[j];
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    if (joint.type == JointType::kRevolute) {
      t = Eigen::Translation3d(joint.origin) * Eigen::AngleAxisd(v, joint.axis) *
          Eigen::Translation3d(-joint.origin);
    } else if (joint.type == JointType::kPrismatic) {
      t = Eigen::Translation3d(v * joint.axis);
    }
    m = t * m;
  }
  return m;
}

Eigen::Isometry3d Kitchen::ObjectPose(int object, const std::vector<double>& q) const {
  return Motion(object, q) * objects[object].pose;
}

std::vector<Primitive> Kitchen::Posed(const std::vector<double>& q) const {
  std::vector<Primitive> out = primitives;
  bool any = false;
  for (double v : q) any = any || v != 0.0;
  if (!any) return out;
  std::vector<Eigen::Isometry3d> motion(objects.size());
  for (size_t i = 0; i < objects.size(); ++i) motion[i] = Motion(static_cast<int>(i), q);
  for (Primitive& p : out) p.pose = motion[p.object] * p.pose;
  return out;
}

int Kitchen::FindObject(const std::string& id) const {
  for (size_t i = 0; i < objects.size(); ++i)
    if (objects[i].id == id) return static_cast<int>(i);
  return -1;
}

Result<Kitchen> GenerateKitchen(const KitchenOptions& options) {
  SOMKB_RETURN_IF_ERROR(options.Validate());
  Builder builder(options);
  return builder.Build();
}

}  // namespace somkb::sim
