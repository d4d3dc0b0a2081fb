// SPDX-License-Identifier: BSD-3-Clause
#include "kitchen_gen/kitchen_gen.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <numbers>
#include <optional>
#include <set>
#include <string_view>
#include <utility>
#include <vector>

#include "somkb/som/vocabulary.h"

namespace somkb::kitchen_gen {
namespace {

namespace v = som::vocab;

constexpr int64_t kDemoT0 = 1700000000;
constexpr int64_t kDemoStep = 600;
// Modules are laid out on a grid; a kitchen is 6 x 5 m, so 7 x 6 m leaves a gap.
constexpr int kModulesPerRow = 16;
constexpr double kModulePitchX = 7.0;
constexpr double kModulePitchY = 6.0;

struct Vec3 {
  double x = 0, y = 0, z = 0;
};
Vec3 operator+(Vec3 a, Vec3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
Vec3 operator-(Vec3 a, Vec3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
Vec3 operator*(double s, Vec3 a) { return {s * a.x, s * a.y, s * a.z}; }
double Dot(Vec3 a, Vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
Vec3 Cross(Vec3 a, Vec3 b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}

// Rotates v about the unit axis a by angle t (Rodrigues).
Vec3 Rotate(Vec3 v, Vec3 a, double t) {
  const double c = std::cos(t), s = std::sin(t);
  return c * v + s * Cross(a, v) + (Dot(a, v) * (1 - c)) * a;
}

// A pose as the demo uses them: a box centre and a yaw about z (degrees).
struct Placement {
  Vec3 center;
  double yaw_deg = 0;
};

// A literal as written: lexical form and datatype IRI.
struct Literal {
  std::string lexical;
  std::string datatype;
};

enum class JointKind { kNone, kHinged, kPrismatic };

// One individual with a pose. Joints are objects too (pose, no dimensions), as
// in ias_semantic_map.owl.
struct Object {
  std::string name;
  std::string cls;
  std::string label;
  std::string parent;  // the whole this is a properPhysicalParts of ("" = none)
  bool has_dims = true;
  bool has_pose = true;  // false: no perceptions (a place), not counted as an object
  Vec3 dims;             // depth (x), width (y), height (z), metres
  std::optional<Literal> depth_lit, width_lit, height_lit;  // unit-typed overrides
  Placement home;
  // Demo only: explicit (time, pose) list; empty means one perception of home at t0.
  std::vector<std::pair<int64_t, Placement>> demo_track;
  bool movable = false;  // small objects that move between spots in generated KBs
  // For moving parts: the relation to their body.
  std::string hinged_to, prismatic_to;
  // For joints.
  JointKind joint = JointKind::kNone;
  std::string joint_body, joint_part, joint_handle, trajectory_owner;
  Vec3 axis;
  double min_value = 0, max_value = 0;
};

struct Module {
  std::vector<Object> objects;
  std::vector<Placement> spots;  // where movable objects can be put
  size_t cup67_home_spot = 0;
};

Object Box(std::string name,
           std::string cls,
           std::string label,
           std::string parent,
           Vec3 c,
           Vec3 dims,
           double yaw = 0) {
  Object o;
  o.name = std::move(name);
  o.cls = std::move(cls);
  o.label = std::move(label);
  o.parent = std::move(parent);
  o.dims = dims;
  o.home = {c, yaw};
  return o;
}

Object JointObject(std::string name,
                   JointKind kind,
                   std::string label,
                   std::string body,
                   std::string part,
                   std::string handle,
                   std::string traj_owner,
                   Vec3 pos,
                   Vec3 axis,
                   double min_value,
                   double max_value) {
  Object o;
  o.name = std::move(name);
  o.cls = kind == JointKind::kHinged ? "HingedJoint" : "PrismaticJoint";
  o.label = std::move(label);
  o.parent = part;
  o.has_dims = false;
  o.home = {pos, 0};
  o.joint = kind;
  o.joint_body = std::move(body);
  o.joint_part = std::move(part);
  o.joint_handle = std::move(handle);
  o.trajectory_owner = std::move(traj_owner);
  o.axis = axis;
  o.min_value = min_value;
  o.max_value = max_value;
  return o;
}

Object Movable(Object o) {
  o.movable = true;
  return o;
}

// A hinged front of a body: the door, its handle and the hinge joint.
struct HingedFront {
  std::string door, door_label;
  Vec3 door_center, door_dims;
  std::string handle, handle_label;
  Vec3 handle_center, handle_dims;
  std::string hinge, hinge_label;
  Vec3 hinge_pos, axis;
  double max_angle = std::numbers::pi / 2;
};

// Appends door, handle and hinge (in that order) of `body`; returns the door.
Object* AddHingedFront(std::vector<Object>* v, const std::string& body, const HingedFront& f) {
  v->push_back(Box(f.door, "Door", f.door_label, body, f.door_center, f.door_dims));
  v->back().hinged_to = body;
  const size_t door = v->size() - 1;
  v->push_back(Box(f.handle, "Handle", f.handle_label, f.door, f.handle_center, f.handle_dims));
  v->push_back(JointObject(f.hinge, JointKind::kHinged, f.hinge_label, body, f.door, f.handle, body,
                           f.hinge_pos, f.axis, 0.0, f.max_angle));
  return &(*v)[door];
}

// The demo kitchen module (see README.md for the same table in prose). Order
// matters: wholes before parts, handles before joints, Cup67 early, so a KB cut
// after a few objects still answers the paper query.
Module BuildModule() {
  const int64_t t0 = kDemoT0, t1 = kDemoT0 + kDemoStep, t2 = kDemoT0 + 2 * kDemoStep;
  Module m;
  auto& v = m.objects;
  // The room is a place without a box: a 6 x 5 x 2.7 m box would make everything
  // "in" the kitchen and the ceiling "on" the table under KnowRob's loose rules.
  v.push_back(Box("Kitchen1", "Kitchen", "kitchen", "", {3.0, 2.5, 1.35}, {6.0, 5.0, 2.7}));
  v.back().has_dims = false;
  v.back().has_pose = false;
  // Cupboard1 with Cup67.
  v.push_back(Box("Cupboard1", "Cupboard", "cupboard left of the drawers", "", {0.30, 0.30, 0.43},
                  {0.60, 0.60, 0.86}));
  AddHingedFront(&v, "Cupboard1",
                 {.door = "Door1",
                  .door_label = "door of cupboard 1",
                  .door_center = {0.61, 0.30, 0.43},
                  .door_dims = {0.02, 0.60, 0.86},
                  .handle = "Handle1",
                  .handle_label = "handle of cupboard 1",
                  .handle_center = {0.64, 0.55, 0.70},
                  .handle_dims = {0.04, 0.02, 0.12},
                  .hinge = "Hinge1",
                  .hinge_label = "hinge of cupboard 1",
                  .hinge_pos = {0.60, 0.00, 0.43},
                  .axis = {0, 0, 1}});
  v.push_back(Movable(Box("Cup67", "Cup", "cup 67", "", {0.30, 0.20, 0.10}, {0.08, 0.08, 0.10})));
  v.back().demo_track = {{t0, {{0.30, 0.20, 0.95}, 0}}, {t1, {{0.30, 0.20, 0.10}, 0}}};
  v.push_back(Movable(Box("Plate1", "DinnerPlate", "plate in cupboard 1", "", {0.30, 0.40, 0.06},
                          {0.24, 0.24, 0.02})));
  v.push_back(
      Box("CounterTop1", "CounterTop", "counter top", "", {0.30, 1.50, 0.88}, {0.60, 3.00, 0.04}));
  // Drawer cabinet.
  v.push_back(Box("Cabinet1", "Cabinet-PieceOfFurniture", "drawer cabinet", "", {0.30, 0.90, 0.43},
                  {0.60, 0.60, 0.86}));
  const double drawer_z[3] = {0.75, 0.49, 0.18};
  const double drawer_h[3] = {0.18, 0.30, 0.28};
  const double handle_z[3] = {0.80, 0.58, 0.28};
  for (int i = 0; i < 3; ++i) {
    const std::string n = std::to_string(i + 1);
    const std::string drawer = "Drawer" + n;
    const std::string handle = "Handle" + std::to_string(i + 2);
    v.push_back(Box(drawer, "Drawer", "drawer " + n + " of the cabinet", "Cabinet1",
                    {0.31, 0.90, drawer_z[i]}, {0.58, 0.56, drawer_h[i]}));
    v.back().prismatic_to = "Cabinet1";
    v.push_back(Box(handle, "Handle", "handle of drawer " + n, drawer, {0.64, 0.90, handle_z[i]},
                    {0.04, 0.20, 0.02}));
    v.push_back(JointObject("PrismaticJoint" + n, JointKind::kPrismatic, "slide of drawer " + n,
                            "Cabinet1", drawer, handle, drawer, {0.60, 0.90, drawer_z[i]},
                            {1, 0, 0}, 0.0, 0.45));
  }
  v.push_back(
      Movable(Box("Fork1", "DinnerFork", "fork", "", {0.30, 0.80, 0.06}, {0.20, 0.03, 0.02})));
  v.push_back(
      Movable(Box("Knife1", "TableKnife", "knife", "", {0.30, 0.90, 0.06}, {0.22, 0.02, 0.02})));
  v.push_back(Movable(
      Box("Spoon1", "Spoon-SilverwarePiece", "spoon", "", {0.30, 1.00, 0.06}, {0.18, 0.04, 0.02})));
  v.push_back(
      Movable(Box("Bowl1", "Bowl-Eating", "bowl", "", {0.30, 0.90, 0.40}, {0.16, 0.16, 0.08})));
  // Dishwasher with a hinged door and a sliding rack, each with a handle.
  v.push_back(
      Box("Dishwasher1", "Dishwasher", "dishwasher", "", {0.30, 1.50, 0.43}, {0.60, 0.60, 0.86}));
  AddHingedFront(&v, "Dishwasher1",
                 {.door = "DishwasherDoor1",
                  .door_label = "dishwasher door",
                  .door_center = {0.61, 1.50, 0.43},
                  .door_dims = {0.02, 0.60, 0.86},
                  .handle = "DishwasherHandle1",
                  .handle_label = "dishwasher door handle",
                  .handle_center = {0.64, 1.50, 0.80},
                  .handle_dims = {0.04, 0.30, 0.02},
                  .hinge = "DishwasherHinge1",
                  .hinge_label = "dishwasher door hinge",
                  .hinge_pos = {0.60, 1.50, 0.00},
                  .axis = {0, 1, 0}});
  v.push_back(Box("DishwasherRack1", "RackOfDishwasher", "dishwasher rack", "Dishwasher1",
                  {0.30, 1.50, 0.25}, {0.50, 0.50, 0.20}));
  v.back().prismatic_to = "Dishwasher1";
  v.push_back(Box("DishwasherHandle2", "Handle", "dishwasher rack handle", "DishwasherRack1",
                  {0.57, 1.50, 0.33}, {0.02, 0.20, 0.02}));
  // A rack is no ContainerArtifact (openingTrajectory's domain): no trajectory.
  v.push_back(JointObject("DishwasherRackJoint1", JointKind::kPrismatic, "dishwasher rack slide",
                          "Dishwasher1", "DishwasherRack1", "DishwasherHandle2", "",
                          {0.55, 1.50, 0.25}, {1, 0, 0}, 0.0, 0.50));
  v.push_back(Movable(Box("Plate3", "DinnerPlate", "plate in the dishwasher", "",
                          {0.30, 1.45, 0.30}, {0.24, 0.02, 0.24})));
  // Sink base cupboard, sink.
  v.push_back(Box("Cupboard2", "Cupboard", "cupboard under the sink", "", {0.30, 2.10, 0.35},
                  {0.60, 0.60, 0.70}));
  AddHingedFront(&v, "Cupboard2",
                 {.door = "Door2",
                  .door_label = "door of cupboard 2",
                  .door_center = {0.61, 2.10, 0.35},
                  .door_dims = {0.02, 0.60, 0.70},
                  .handle = "Handle5",
                  .handle_label = "handle of cupboard 2",
                  .handle_center = {0.64, 1.85, 0.60},
                  .handle_dims = {0.04, 0.02, 0.12},
                  .hinge = "Hinge2",
                  .hinge_label = "hinge of cupboard 2",
                  .hinge_pos = {0.60, 2.40, 0.35},
                  .axis = {0, 0, 1}});
  v.push_back(Movable(Box("Sponge1", "Sponge-CleaningImplement", "sponge", "", {0.30, 2.10, 0.05},
                          {0.10, 0.07, 0.03})));
  v.push_back(Box("Sink1", "Sink", "sink", "", {0.33, 2.10, 0.81}, {0.45, 0.50, 0.18}));
  // Oven, microwave.
  v.push_back(Box("Oven1", "Oven", "oven", "", {0.30, 2.70, 0.43}, {0.60, 0.60, 0.86}));
  AddHingedFront(&v, "Oven1",
                 {.door = "OvenDoor1",
                  .door_label = "oven door",
                  .door_center = {0.61, 2.70, 0.43},
                  .door_dims = {0.02, 0.60, 0.86},
                  .handle = "OvenHandle1",
                  .handle_label = "oven door handle",
                  .handle_center = {0.64, 2.70, 0.78},
                  .handle_dims = {0.04, 0.40, 0.02},
                  .hinge = "OvenHinge1",
                  .hinge_label = "oven door hinge",
                  .hinge_pos = {0.60, 2.70, 0.00},
                  .axis = {0, 1, 0}});
  v.push_back(Box("MicrowaveOven1", "MicrowaveOven", "microwave", "", {0.30, 2.75, 1.05},
                  {0.40, 0.45, 0.30}));
  // Refrigerator with a unit-typed door.
  v.push_back(Box("Refrigerator1", "Refrigerator", "refrigerator", "", {0.35, 3.40, 0.90},
                  {0.70, 0.60, 1.80}));
  Object* fridge_door = AddHingedFront(&v, "Refrigerator1",
                                       {.door = "FridgeDoor1",
                                        .door_label = "refrigerator door",
                                        .door_center = {0.72, 3.40, 0.90},
                                        .door_dims = {0.04, 0.60, 1.78},
                                        .handle = "FridgeHandle1",
                                        .handle_label = "refrigerator handle",
                                        .handle_center = {0.76, 3.15, 1.10},
                                        .handle_dims = {0.04, 0.03, 0.30},
                                        .hinge = "FridgeHinge1",
                                        .hinge_label = "refrigerator door hinge",
                                        .hinge_pos = {0.70, 3.70, 0.90},
                                        .axis = {0, 0, 1},
                                        .max_angle = 2 * std::numbers::pi / 3});
  // The door's size in units other than metres, to exercise unit-aware reading.
  fridge_door->width_lit = Literal{"60.0", std::string(kUnitNs) + "Centimeter"};
  fridge_door->height_lit = Literal{"1780.0", std::string(kUnitNs) + "Millimeter"};
  v.push_back(Movable(Box("Bottle2", "DrinkingBottle", "water bottle", "", {0.35, 3.30, 1.20},
                          {0.07, 0.07, 0.25})));
  // The rotated table.
  v.push_back(Box("Table1", "KitchenTable", "kitchen table", "", {2.50, 2.00, 0.375},
                  {0.80, 1.20, 0.75}, 30));
  v.push_back(Movable(Box("Plate4", "DinnerPlate", "plate on the table", "", {2.50, 2.00, 0.76},
                          {0.24, 0.24, 0.02}, 30)));
  // Things that move in the demo.
  v.push_back(
      Movable(Box("Mug1", "DrinkingMug", "mug", "", {0.30, 0.40, 0.95}, {0.09, 0.09, 0.10})));
  v.back().demo_track = {{t0, {{0.30, 0.40, 0.95}, 0}},
                         {t1, {{0.30, 1.00, 0.95}, 0}},
                         {t2, {{2.5232, 2.3598, 0.80}, 30}}};
  v.push_back(Movable(Box("Bottle1", "DrinkingBottle", "juice bottle", "", {2.4768, 1.6402, 0.875},
                          {0.07, 0.07, 0.25}, 30)));
  v.back().demo_track = {{t0, {{2.4768, 1.6402, 0.875}, 30}},
                         {t1, {{0.30, 1.60, 1.025}, 0}},
                         {t2, {{0.35, 3.50, 1.20}, 0}}};
  v.push_back(Movable(Box("Plate2", "DinnerPlate", "plate on the counter", "", {0.30, 1.35, 0.91},
                          {0.24, 0.24, 0.02})));
  v.back().demo_track = {
      {t0, {{0.30, 1.35, 0.91}, 0}}, {t1, {{0.30, 1.35, 0.91}, 0}}, {t2, {{0.30, 1.35, 0.91}, 0}}};
  // The room.
  v.push_back(Box("Floor1", "FloorInAConstruction", "kitchen floor", "", {3.0, 2.5, -0.01},
                  {6.0, 5.0, 0.02}));
  v.push_back(Box("WallBack1", "WallOfAConstruction", "back wall", "", {-0.05, 2.5, 1.35},
                  {0.1, 5.0, 2.7}));
  v.push_back(Box("WallFront1", "WallOfAConstruction", "front wall", "", {6.05, 2.5, 1.35},
                  {0.1, 5.0, 2.7}));
  v.push_back(Box("WallLeft1", "WallOfAConstruction", "left wall", "", {3.0, -0.05, 1.35},
                  {6.0, 0.1, 2.7}));
  v.push_back(Box("WallRight1", "WallOfAConstruction", "right wall", "", {3.0, 5.05, 1.35},
                  {6.0, 0.1, 2.7}));

  // Spots for moving objects in generated KBs (centre heights suit small objects
  // up to 0.10 m tall; what stands on the counter or table rests on its top).
  m.spots = {
      {{0.30, 0.20, 0.10}, 0},       // 0: inside Cupboard1 (Cup67's home)
      {{0.30, 0.42, 0.10}, 0},       // inside Cupboard1
      {{0.30, 0.85, 0.10}, 0},       // inside Drawer3
      {{0.30, 0.95, 0.40}, 0},       // inside Drawer2
      {{0.30, 1.50, 0.30}, 0},       // in the dishwasher rack
      {{0.30, 2.10, 0.10}, 0},       // inside Cupboard2
      {{0.35, 3.30, 1.20}, 0},       // inside Refrigerator1
      {{0.30, 0.25, 0.95}, 0},       // on CounterTop1
      {{0.30, 1.00, 0.95}, 0},       // on CounterTop1
      {{0.30, 1.60, 0.95}, 0},       // on CounterTop1
      {{2.5232, 2.3598, 0.80}, 30},  // on Table1
      {{2.4768, 1.6402, 0.80}, 30},  // on Table1
  };
  m.cup67_home_spot = 0;
  return m;
}

// Numbers as KnowRob writes xsd:float: shortest round trip of the value rounded
// to 1e-7, always with a decimal point.
std::string Num(double v) {
  if (std::abs(v) < 5e-8) v = 0;
  v = std::round(v * 1e7) / 1e7;
  if (v == 0) v = 0;  // no "-0"
  std::string s = fmt::format("{}", v);
  if (s.find_first_of(".en") == std::string::npos) s += ".0";
  return s;
}

bool IsPnLocal(std::string_view s) {
  if (s.empty() || s.front() == '-' || s.front() == '.' || s.back() == '.') return false;
  return std::all_of(s.begin(), s.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
           c == '-' || c == '.';
  });
}

// Streams triples in Turtle (grouped per subject) or N-Triples.
class Writer {
 public:
  Writer(std::ostream& out, Format format) : out_(out), format_(format) {}

  void Header(std::string_view comment) {
    if (format_ != Format::kTurtle) return;
    buf_ += comment;
    buf_ +=
        "@prefix rdf:     <http://www.w3.org/1999/02/22-rdf-syntax-ns#> .\n"
        "@prefix rdfs:    <http://www.w3.org/2000/01/rdf-schema#> .\n"
        "@prefix owl:     <http://www.w3.org/2002/07/owl#> .\n"
        "@prefix xsd:     <http://www.w3.org/2001/XMLSchema#> .\n"
        "@prefix knowrob: <http://knowrob.org/kb/knowrob.owl#> .\n"
        "@prefix unit:    <http://qudt.org/vocab/unit#> .\n\n";
  }

  void Comment(std::string_view text) {
    if (format_ != Format::kTurtle) return;
    End();
    buf_ += "# ";
    buf_ += text;
    buf_ += "\n";
  }

  // Starts (or continues) the block of subject `s` (a knowrob local name).
  void Subject(std::string_view s) {
    if (!subject_.empty() && subject_ == s) return;
    End();
    subject_ = s;
    first_ = true;
  }

  // Predicates and classes are full IRIs (som/vocabulary.h); subjects and
  // objects are local names of generated individuals in KnowRob's namespace.
  void Named(std::string_view cls) {
    Add(std::string(v::kRdfType), std::string(v::kOwlNamedIndividual));
    Add(std::string(v::kRdfType), std::string(cls));
  }
  void Rel(std::string_view p, std::string_view o) { Add(std::string(p), Kr(o)); }
  void Float(std::string_view p, double value) {
    AddLiteral(std::string(p), Num(value), std::string(v::kXsdFloat), "");
  }
  void Lit(std::string_view p, const Literal& l) {
    AddLiteral(std::string(p), l.lexical, l.datatype, "");
  }
  void Label(std::string_view text) {
    AddLiteral(std::string(v::kRdfsLabel), std::string(text), "", "en");
  }

  void End() {
    if (subject_.empty()) return;
    if (format_ == Format::kTurtle && !first_) buf_ += " .\n\n";
    subject_.clear();
    Flush(false);
  }

  void Finish() {
    End();
    Flush(true);
  }

  int64_t triples() const { return triples_; }
  bool failed() const { return !out_; }

 private:
  static std::string Kr(std::string_view local) {
    return std::string(kKnowrobNs) + std::string(local);
  }

  void Add(const std::string& p, const std::string& o) {
    Emit(p, [&](std::string* b) { AppendIri(b, o); });
  }

  void AddLiteral(const std::string& p,
                  const std::string& lexical,
                  const std::string& datatype,
                  const std::string& lang) {
    Emit(p, [&](std::string* b) {
      *b += '"';
      for (char c : lexical) {
        if (c == '"' || c == '\\') *b += '\\';
        *b += c;
      }
      *b += '"';
      if (!lang.empty()) {
        *b += '@';
        *b += lang;
      } else if (!datatype.empty()) {
        *b += "^^";
        AppendIri(b, datatype);
      }
    });
  }

  template <typename F>
  void Emit(const std::string& p, F&& object) {
    ++triples_;
    const std::string s = Kr(subject_);
    if (format_ == Format::kNTriples) {
      AppendIri(&buf_, s);
      buf_ += ' ';
      AppendIri(&buf_, p);
      buf_ += ' ';
      object(&buf_);
      buf_ += " .\n";
      return;
    }
    if (first_) {
      AppendIri(&buf_, s);
      buf_ += ' ';
      first_ = false;
    } else if (p == last_predicate_) {
      buf_ += " , ";
      object(&buf_);
      return;
    } else {
      buf_ += " ;\n    ";
    }
    last_predicate_ = p;
    if (p == v::kRdfType) {
      buf_ += 'a';
    } else {
      AppendIri(&buf_, p);
    }
    buf_ += ' ';
    object(&buf_);
  }

  void AppendIri(std::string* b, std::string_view iri) const {
    if (format_ == Format::kTurtle) {
      static constexpr std::pair<std::string_view, std::string_view> kPrefixes[] = {
          {v::kKnowrob, "knowrob:"}, {v::kRdf, "rdf:"}, {v::kRdfs, "rdfs:"},
          {v::kOwl, "owl:"},         {v::kXsd, "xsd:"}, {v::kUnit, "unit:"},
      };
      for (const auto& [ns, prefix] : kPrefixes) {
        if (iri.substr(0, ns.size()) == ns && IsPnLocal(iri.substr(ns.size()))) {
          *b += prefix;
          *b += iri.substr(ns.size());
          return;
        }
      }
    }
    *b += '<';
    *b += iri;
    *b += '>';
  }

  void Flush(bool force) {
    if (force || buf_.size() > (1u << 16)) {
      out_.write(buf_.data(), static_cast<std::streamsize>(buf_.size()));
      buf_.clear();
    }
  }

  std::ostream& out_;
  Format format_;
  std::string buf_;
  std::string subject_;
  std::string last_predicate_;
  bool first_ = true;
  int64_t triples_ = 0;
};

// Small deterministic generator (splitmix64): the same on every platform,
// unlike std::uniform_int_distribution.
class Rng {
 public:
  explicit Rng(uint64_t seed) : state_(seed) {}
  uint64_t Next() {
    uint64_t z = (state_ += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  size_t Below(size_t n) { return static_cast<size_t>(Next() % n); }
  double Uniform(double lo, double hi) {
    return lo + (hi - lo) * static_cast<double>(Next() >> 11) / static_cast<double>(1ULL << 53);
  }

 private:
  uint64_t state_;
};

// Emits one kitchen module: `suffix` renames ("" or "_k"), `offset` moves it.
class ModuleEmitter {
 public:
  ModuleEmitter(Writer* w, std::string map, KitchenStats* stats, std::set<int64_t>* times)
      : w_(w), map_(std::move(map)), stats_(stats), times_(times) {}

  // Emits objects of `m` in order until `budget` objects are written; returns
  // how many were written. `tracks[i]` are the perceptions of object i.
  int64_t Emit(const Module& m,
               const std::string& suffix,
               const std::string& label_suffix,
               Vec3 offset,
               const std::vector<std::vector<std::pair<int64_t, Placement>>>& tracks,
               int64_t budget) {
    suffix_ = suffix;
    std::map<std::string, const Object*> by_name;
    for (const Object& o : m.objects) by_name[o.name] = &o;
    std::set<std::string> written;
    int64_t count = 0;
    for (size_t i = 0; i < m.objects.size() && count < budget; ++i) {
      const Object& o = m.objects[i];
      const std::string name = N(o.name);
      w_->Subject(name);
      w_->Named(v::Knowrob(o.cls));
      w_->Label(o.label + label_suffix);
      w_->Rel(v::kDescribedInMap, map_);
      if (o.has_dims) {
        if (o.depth_lit)
          w_->Lit(v::kDepthOfObject, *o.depth_lit);
        else
          w_->Float(v::kDepthOfObject, o.dims.x);
        if (o.width_lit)
          w_->Lit(v::kWidthOfObject, *o.width_lit);
        else
          w_->Float(v::kWidthOfObject, o.dims.y);
        if (o.height_lit)
          w_->Lit(v::kHeightOfObject, *o.height_lit);
        else
          w_->Float(v::kHeightOfObject, o.dims.z);
      }
      if (!o.hinged_to.empty()) w_->Rel(v::kHingedTo, N(o.hinged_to));
      if (!o.prismatic_to.empty()) w_->Rel(v::kPrismaticallyConnectedTo, N(o.prismatic_to));
      const auto& track = tracks[i];
      if (o.has_pose) w_->Rel(v::kLatestDetectionOfObject, PerceptionName(name, track.size() - 1));
      if (o.joint != JointKind::kNone) EmitJoint(o, by_name, offset);
      if (!o.parent.empty() && written.count(o.parent)) {
        w_->Subject(N(o.parent));
        w_->Rel(v::kProperPhysicalParts, name);
      }
      written.insert(o.name);
      if (!o.has_pose) continue;
      for (size_t k = 0; k < track.size(); ++k) EmitPerception(name, k, track[k], offset);
      ++count;
      ++stats_->objects;
    }
    return count;
  }

 private:
  std::string N(const std::string& base) const { return base + suffix_; }

  static std::string PerceptionName(const std::string& obj, size_t k) {
    return "SemanticMapPerception_" + obj + "_" + std::to_string(k);
  }

  void EmitPerception(const std::string& obj,
                      size_t k,
                      const std::pair<int64_t, Placement>& at,
                      Vec3 offset) {
    const std::string p = PerceptionName(obj, k);
    const std::string mat = "RotationMatrix3D_" + obj + "_" + std::to_string(k);
    const std::string tp(v::LocalName(v::TimePointIri(static_cast<double>(at.first))));
    w_->Subject(p);
    w_->Named(v::kSemanticMapPerception);
    w_->Rel(v::kObjectActedOn, obj);
    w_->Rel(v::kEventOccursAt, mat);
    w_->Rel(v::kStartTime, tp);
    if (k > 0) w_->Rel(v::kPreviousDetectionOfObject, PerceptionName(obj, k - 1));
    const double yaw = at.second.yaw_deg * std::numbers::pi / 180.0;
    const double c = std::cos(yaw), s = std::sin(yaw);
    const Vec3 t = at.second.center + offset;
    const double m[4][4] = {{c, -s, 0, t.x}, {s, c, 0, t.y}, {0, 0, 1, t.z}, {0, 0, 0, 1}};
    w_->Subject(mat);
    w_->Named(v::kRotationMatrix3D);
    for (int r = 0; r < 4; ++r) {
      for (int col = 0; col < 4; ++col)
        w_->Float(v::kMatrixElements[static_cast<size_t>(4 * r + col)], m[r][col]);
    }
    times_->insert(at.first);
    ++stats_->perceptions;
  }

  void EmitJoint(const Object& j,
                 const std::map<std::string, const Object*>& by_name,
                 Vec3 offset) {
    const std::string name = N(j.name);
    w_->Rel(v::kConnectedToRigidly, N(j.joint_body));
    w_->Rel(v::kConnectedToRigidly, N(j.joint_part));
    w_->Float(v::kMinJointValue, j.min_value);
    w_->Float(v::kMaxJointValue, j.max_value);
    w_->Rel(v::kDirection, name + "_Direction");
    const Object* handle = by_name.at(j.joint_handle);
    const Vec3 rel = handle->home.center - j.home.center;
    if (j.joint == JointKind::kHinged) {
      const Vec3 radial = rel - Dot(rel, j.axis) * j.axis;
      w_->Float(v::kTurnRadius, std::sqrt(Dot(radial, radial)));
    }
    w_->Subject(name + "_Direction");
    w_->Named(v::kVector);
    w_->Float(v::kVectorX, j.axis.x);
    w_->Float(v::kVectorY, j.axis.y);
    w_->Float(v::kVectorZ, j.axis.z);
    ++stats_->joints;
    if (j.trajectory_owner.empty()) return;
    // The handle's path while opening, closed first.
    std::vector<Vec3> points;
    if (j.joint == JointKind::kHinged) {
      const double end = std::min(j.max_value, std::numbers::pi / 2);
      // Swing outwards (+x, away from the wall): pick the sign that does.
      const double sign = Rotate(rel, j.axis, end).x >= Rotate(rel, j.axis, -end).x ? 1.0 : -1.0;
      for (int i = 0; i <= 6; ++i) {
        points.push_back(j.home.center + Rotate(rel, j.axis, sign * end * i / 6.0));
      }
    } else {
      for (int i = 0; i <= 3; ++i) {
        points.push_back(handle->home.center + (j.max_value * i / 3.0) * j.axis);
      }
    }
    const std::string traj = "OpeningTrajectory_" + N(j.trajectory_owner);
    w_->Subject(N(j.trajectory_owner));
    w_->Rel(v::kOpeningTrajectory, traj);
    w_->Subject(traj);
    w_->Named(v::kTrajectory);
    w_->Label("opening trajectory of " + N(j.trajectory_owner));
    w_->Rel(v::kFirstPointOnTrajectory, traj + "_P0");
    for (size_t i = 0; i < points.size(); ++i)
      w_->Rel(v::kPointOnTrajectoryProp, traj + "_P" + std::to_string(i));
    for (size_t i = 0; i < points.size(); ++i) {
      w_->Subject(traj + "_P" + std::to_string(i));
      w_->Named(v::kPointOnTrajectory);
      const Vec3 p = points[i] + offset;
      w_->Float(v::kXCoord, p.x);
      w_->Float(v::kYCoord, p.y);
      w_->Float(v::kZCoord, p.z);
    }
    ++stats_->trajectories;
  }

  Writer* w_;
  std::string map_;
  KitchenStats* stats_;
  std::set<int64_t>* times_;
  std::string suffix_;
};

void EmitMap(Writer* w, const std::string& map, const std::string& label) {
  w->Subject(map);
  w->Named(v::kSemanticEnvironmentMap);
  w->Label(label);
}

void EmitTimes(Writer* w, const std::set<int64_t>& times) {
  w->Comment("Time points");
  for (int64_t t : times) {
    w->Subject(std::string(v::LocalName(v::TimePointIri(static_cast<double>(t)))));
    w->Named(v::kTimePoint);
  }
}

Status StreamError() {
  return IOError(
      "writing the kitchen KB failed (disk full or stream closed): check the output path and free "
      "space");
}

}  // namespace

bool GeneratorOptions::IsValid(std::string* error) const {
  auto fail = [&](std::string m) {
    if (error) *error = std::move(m);
    return false;
  };
  if (num_objects < 1)
    return fail(fmt::format("num_objects is {}: ask for at least 1 object", num_objects));
  if (num_objects > 10'000'000)
    return fail(fmt::format("num_objects is {}: at most 10,000,000", num_objects));
  if (perceptions_per_object < 1 || perceptions_per_object > 10'000) {
    return fail(
        fmt::format("perceptions_per_object is {}: use 1 .. 10,000", perceptions_per_object));
  }
  if (time_step < 1)
    return fail(fmt::format("time_step is {}: use a positive number of seconds", time_step));
  if (start_time < 0)
    return fail(fmt::format("start_time is {}: use seconds since the epoch (>= 0)", start_time));
  return true;
}

Result<KitchenStats> WriteDemoKitchen(std::ostream& out, Format format) {
  const Module m = BuildModule();
  Writer w(out, format);
  w.Header(
      "# somkb demo kitchen: a semantic object map in KnowRob's structure (see "
      "tools/kitchen_gen/README.md).\n"
      "# Generated by somkb_gen_kitchen --demo; do not edit by hand.\n\n");
  KitchenStats stats;
  stats.modules = 1;
  std::set<int64_t> times;
  EmitMap(&w, "DemoKitchenMap", "demo kitchen");
  std::vector<std::vector<std::pair<int64_t, Placement>>> tracks;
  for (const Object& o : m.objects) {
    if (!o.demo_track.empty()) {
      tracks.push_back(o.demo_track);
    } else {
      tracks.push_back({{kDemoT0, o.home}});
    }
  }
  ModuleEmitter e(&w, "DemoKitchenMap", &stats, &times);
  e.Emit(m, "", "", {0, 0, 0}, tracks, static_cast<int64_t>(m.objects.size()));
  EmitTimes(&w, times);
  w.Finish();
  if (w.failed()) return StreamError();
  stats.triples = w.triples();
  return stats;
}

Result<KitchenStats> WriteGeneratedKitchen(const GeneratorOptions& options, std::ostream& out) {
  std::string error;
  if (!options.IsValid(&error)) return InvalidArgumentError("kitchen generator: " + error);
  const Module m = BuildModule();
  Writer w(out, options.format);
  w.Header(
      fmt::format("# somkb generated kitchens: {} objects, {} perceptions each, seed {} "
                  "(somkb_gen_kitchen).\n\n",
                  options.num_objects, options.perceptions_per_object, options.seed));
  KitchenStats stats;
  std::set<int64_t> times;
  const std::string map = "GeneratedKitchenMap";
  EmitMap(&w, map, "generated kitchens");
  ModuleEmitter e(&w, map, &stats, &times);
  Rng rng(options.seed);
  const int p = options.perceptions_per_object;
  int64_t remaining = options.num_objects;
  for (int64_t k = 0; remaining > 0; ++k) {
    std::vector<std::vector<std::pair<int64_t, Placement>>> tracks;
    for (const Object& o : m.objects) {
      std::vector<std::pair<int64_t, Placement>> track;
      for (int j = 0; j < p; ++j) {
        const int64_t t = options.start_time + options.time_step * j;
        Placement at = o.home;
        if (o.movable) {
          const bool cup67_last = o.name == "Cup67" && j == p - 1;
          const Placement& spot =
              m.spots[cup67_last ? m.cup67_home_spot : rng.Below(m.spots.size())];
          at = spot;
          // Stand the object on the spot's support: spots are given for 0.10 m tall things.
          at.center.z += (o.dims.z - 0.10) / 2;
          if (!cup67_last) {
            at.center.x += rng.Uniform(-0.02, 0.02);
            at.center.y += rng.Uniform(-0.02, 0.02);
          }
        }
        track.emplace_back(t, at);
      }
      tracks.push_back(std::move(track));
    }
    const Vec3 offset{kModulePitchX * static_cast<double>(k % kModulesPerRow),
                      kModulePitchY * static_cast<double>(k / kModulesPerRow), 0};
    const std::string suffix = k == 0 ? "" : "_" + std::to_string(k);
    const std::string label_suffix = k == 0 ? "" : " (kitchen " + std::to_string(k) + ")";
    w.Comment(fmt::format("Kitchen module {}", k));
    remaining -= e.Emit(m, suffix, label_suffix, offset, tracks, remaining);
    ++stats.modules;
  }
  EmitTimes(&w, times);
  w.Finish();
  if (w.failed()) return StreamError();
  stats.triples = w.triples();
  return stats;
}

namespace {

// Runs `write` on a file stream at `path`, turning stream failures into IOError.
template <typename WriteFn>
Result<KitchenStats> WriteToFile(const std::filesystem::path& path, WriteFn&& write) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out)
    return IOError("cannot write " + path.string() +
                   ": check that its folder exists and is writable");
  Result<KitchenStats> stats = write(out);
  out.close();
  if (stats.ok() && !out)
    return IOError("writing " + path.string() + " failed: check free disk space");
  return stats;
}

}  // namespace

Result<KitchenStats> WriteGeneratedKitchenFile(const GeneratorOptions& options,
                                               const std::filesystem::path& path) {
  return WriteToFile(path, [&](std::ostream& out) { return WriteGeneratedKitchen(options, out); });
}

Result<KitchenStats> WriteDemoKitchenFile(const std::filesystem::path& path, Format format) {
  return WriteToFile(path, [&](std::ostream& out) { return WriteDemoKitchen(out, format); });
}

}  // namespace somkb::kitchen_gen
