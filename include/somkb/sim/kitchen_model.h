// SPDX-License-Identifier: BSD-3-Clause
//
// A procedural kitchen with complete ground truth: every cabinet, door,
// drawer, handle, joint and household item is known, so the mapping
// pipeline can be measured against it. Geometry is a set of analytic
// primitives (boxes and vertical cylinders) that the simulator ray casts;
// the semantic layer (objects, joints, handles) uses KnowRob class names.
//
// World frame: x along the back wall (the counter run), y into the room
// (cabinet fronts face +y), z up; metres and radians throughout.
//
// Thread safety: a Kitchen is a plain value; const access is thread-safe.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "somkb/base/result.h"
#include "somkb/base/status.h"

namespace somkb::sim {

// How a surface's colour varies over it (in the primitive's local metres).
enum class SurfacePattern { kPlain, kWoodGrain, kTiles, kBrushedMetal };

// The look of a surface. Specular surfaces (polished metal) return no
// Kinect depth but are visible in colour.
struct Material {
  Eigen::Vector3f albedo{0.8f, 0.8f, 0.8f};  // linear RGB in [0, 1]
  SurfacePattern pattern = SurfacePattern::kPlain;
  float pattern_scale = 0.15f;  // tile edge or grain period, metres
  bool specular = false;
};

// The analytic shapes the renderer intersects.
enum class PrimitiveShape { kBox, kCylinder };

// One rigid piece of surface. Boxes are centred on `pose` with half sizes
// `half_extents`; cylinders have their axis along the local z axis, radius
// half_extents.x() and half height half_extents.z().
struct Primitive {
  PrimitiveShape shape = PrimitiveShape::kBox;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  // world, in the rest (closed) state
  Eigen::Vector3d half_extents = Eigen::Vector3d::Constant(0.5);
  Material material;
  int object = -1;  // index into Kitchen::objects of the object this belongs to
};

// A thing of the map: furniture, an appliance, a part, a structural surface.
struct KitchenObject {
  std::string id;     // KnowRob-style instance name, e.g. "Cupboard3"
  std::string klass;  // KnowRob class local name, e.g. "Cupboard", "Handle"
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  // centre of its box, world, rest state
  Eigen::Vector3d dimensions = Eigen::Vector3d::Zero();    // full extents along its local x, y, z
  int parent = -1;         // index of the object it is part of or rests on; -1 for none
  std::vector<int> parts;  // indices of objects whose parent is this one
  int joint = -1;          // index of the joint that connects it to its parent; -1 for none
};

// How a part moves relative to its parent.
enum class JointType { kRevolute, kPrismatic, kFixed };

// The articulation between a parent object and a child part. A revolute
// joint turns the child about `axis` through `origin` by q radians; a
// prismatic one moves it by q metres along `axis`. q = 0 is closed.
struct Joint {
  std::string id;  // e.g. "HingedJoint12"
  JointType type = JointType::kFixed;
  int parent = -1;                                   // object index
  int child = -1;                                    // object index
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();   // unit, world
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  // a point on the axis, world
  double lower = 0.0;
  double upper = 0.0;
};

// The two handle designs SOM+ detects.
enum class HandleKind { kBar, kKnob };

// A handle of a door or drawer (its geometry is the primitives of `object`).
struct Handle {
  int object = -1;       // the Handle object
  int attached_to = -1;  // the Door or Drawer object it opens
  HandleKind kind = HandleKind::kBar;
  bool specular = false;  // polished metal: no depth, visible in colour
  bool vertical = true;   // bar orientation (knobs: true)
};

// The knobs of the generator. Validate() names the first bad field.
struct KitchenOptions {
  uint64_t seed = 1;
  int cabinets = 5;          // base cabinet units (cupboards and drawer stacks), 1..20
  int wall_cabinets = -1;    // wall cupboards over the base run; -1 = one per base cabinet
  double room_width = 0.0;   // metres along the counter; 0 = fit the run plus space
  double room_depth = 3.6;   // metres, back wall to opposite wall
  double room_height = 2.6;  // metres
  int items = -1;            // cups, plates, bottles; -1 = a few per surface
  Status Validate() const;
};

// A generated kitchen: its geometry and its truth.
struct Kitchen {
  KitchenOptions options;
  Eigen::Vector3d room_size = Eigen::Vector3d::Zero();  // interior, from the origin
  double run_begin_x = 0.0;  // the base cabinet run spans [run_begin_x, run_end_x] in x
  double run_end_x = 0.0;
  double front_y = 0.0;  // y of the base cabinet fronts
  double counter_height = 0.0;
  Eigen::Vector3d light = Eigen::Vector3d::Zero();  // the ceiling light used for shading
  std::vector<KitchenObject> objects;
  std::vector<Primitive> primitives;
  std::vector<Joint> joints;
  std::vector<Handle> handles;

  // The rigid motion of object `object` when joint j is at q[j] (q may be
  // empty or short: missing joints are closed). Composes the chain of joints
  // from the root to the object.
  Eigen::Isometry3d Motion(int object, const std::vector<double>& q) const;
  // The world pose of an object's box with the joints at q.
  Eigen::Isometry3d ObjectPose(int object, const std::vector<double>& q) const;
  // All primitives moved to the joint state q.
  std::vector<Primitive> Posed(const std::vector<double>& q) const;
  // Index of the object with this id, or -1.
  int FindObject(const std::string& id) const;
};

// Builds a kitchen from the options (InvalidArgument naming the bad field).
Result<Kitchen> GenerateKitchen(const KitchenOptions& options);

// "revolute", "prismatic", "fixed".
const char* JointTypeName(JointType type);

}  // namespace somkb::sim
