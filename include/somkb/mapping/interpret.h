// SPDX-License-Identifier: BSD-3-Clause
//
// Interpretation of a registered capture into a Semantic Object Map (SOM+,
// Pangercic et al. 2012): planes of every organised view (planes.h) merged in
// the world frame into map planes, classified (floor, ceiling, wall,
// horizontal support, vertical front), the room frame (z = floor normal, x
// along the longest wall), fronts split into single door/drawer rectangles by
// the gaps between them, handles (geometric: points proud of a front;
// specular: depth holes inside a front) attached to their fronts, and each
// front classed as Drawer, Door or appliance front.
//
// Poses are in the world frame of the views' poses (the import's
// trajectory.txt); T_world_room relates it to the room-aligned frame.
//
// Thread safety: Interpret is a pure function of its inputs.
#pragma once

#include <Eigen/Geometry>
#include <functional>
#include <string>
#include <vector>

#include "somkb/base/result.h"
#include "somkb/mapping/capture.h"
#include "somkb/mapping/planes.h"
#include "somkb/mapping/surface_objects.h"

namespace somkb::mapping {

// What a map plane is.
enum class PlaneClass { kFloor, kCeiling, kWall, kSupport, kFront, kOther };
const char* PlaneClassName(
    PlaneClass c);  // "floor", "ceiling", "wall", "support", "front", "other"

// A plane of the map: the union of view planes that are one surface.
struct MapPlane {
  PlaneFit fit;          // world; a vertical plane's normal faces the cameras that saw it
  PointMoments moments;  // world, of every pixel merged into it
  PlaneClass klass = PlaneClass::kOther;
  // Extent in the plane's own frame: origin at the centroid, x/y in-plane
  // (for vertical planes x horizontal, y up), z the normal.
  Eigen::Isometry3d T_world_plane = Eigen::Isometry3d::Identity();
  Eigen::Vector2d min = Eigen::Vector2d::Zero();  // m, in-plane bounding box of occupied cells
  Eigen::Vector2d max = Eigen::Vector2d::Zero();
  std::vector<Eigen::Vector2d> hull;  // convex hull of the occupied cells, plane frame
  double area = 0.0;                  // m^2 of occupied cells
  std::vector<int> views;             // indices of the views that saw it
};

// One door/drawer/appliance front: a rectangle on a front plane.
enum class FrontClass { kDrawer, kDoor, kAppliance };
const char* FrontClassName(
    FrontClass c);  // KnowRob local names: "Drawer", "Door", "ApplianceFront"

// How a door hangs: the hinge is on the side opposite its handle.
enum class HingeSide { kNone, kLeft, kRight, kBottom };

struct Handle3d;

struct Front {
  int plane = -1;  // index into SemanticMap::planes
  // Centre of the rectangle on the front face; x along the width
  // (horizontal), y up, z the outward normal.
  Eigen::Isometry3d T_world_front = Eigen::Isometry3d::Identity();
  double width = 0.0;   // m
  double height = 0.0;  // m
  FrontClass klass = FrontClass::kDoor;
  HingeSide hinge = HingeSide::kNone;
  double confidence = 0.0;   // 0..1, of klass
  std::vector<int> handles;  // indices into SemanticMap::handles
};

// A handle attached to a front.
struct Handle3d {
  int front = -1;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // world, centre of its box
  Eigen::Vector3d size = Eigen::Vector3d::Zero();      // along the front's x, y and out of it (m)
  bool bar = true;                                     // bar or knob
  bool vertical = true;                                // a bar's long axis is vertical
  bool specular = false;                               // found from depth holes, not from points
  double confidence = 0.0;
};

// A cabinet body: an oriented cuboid behind one or more fronts.
struct Cabinet {
  Eigen::Isometry3d T_world_box = Eigen::Isometry3d::Identity();  // centre; axes as the fronts'
  Eigen::Vector3d size = Eigen::Vector3d::Zero();                 // width, height, depth (m)
  std::vector<int> fronts;
};

// Options of Interpret.
struct InterpretOptions {
  PlaneSegmentOptions segment;
  double merge_angle_deg = 8.0;    // view planes join a map plane within this angle
  double merge_offset = 0.025;     //   and this distance (m)
  double extent_cell = 0.04;       // m; occupancy raster of map planes (extents, merging)
  int min_view_pixels = 600;       // smaller view planes are not merged
  double min_plane_area = 0.02;    // m^2; smaller map planes are dropped
  double front_cell = 0.004;       // m; raster of a front plane for gaps and handles
  double handle_min_proud = 0.01;  // m; handle points are this far in front of a front
  double handle_max_proud = 0.06;  //   and at most this far (a counter edge stands out 6+ cm)
  int max_views = 0;               // 0 = all; else every k-th view so at most this many
  SurfaceObjectOptions objects;    // objects on counters, tables and shelves
  // Shift each view in a front's plane onto the others' gaps and handles
  // before voting (registration error of a few mm blurs 6 mm gaps).
  bool align_views_on_fronts = true;
  std::function<void(const std::string& stage, std::size_t done, std::size_t total)> progress;
  Status Validate() const;
};

// The interpreted map.
struct SemanticMap {
  Eigen::Isometry3d T_world_room = Eigen::Isometry3d::Identity();  // room frame in the world
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();                   // world; gravity is -up
  bool floor_found = false;
  std::vector<MapPlane> planes;
  std::vector<Front> fronts;
  std::vector<Handle3d> handles;
  std::vector<Cabinet> cabinets;
  // Objects standing on the support planes.
  std::vector<SurfaceObject> objects;
  double segment_seconds = 0.0;  // total time in SegmentPlanes
  double seconds = 0.0;          // total wall time
  std::size_t views = 0;
};

// A loaded view with its world pose (world_from_camera).
struct PosedView {
  View view;
  CameraIntrinsics intrinsics;  // to cast the rays of pixels without depth
  Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();
};

// Interprets posed organised views. `up_hint` is the world direction that
// is roughly up (z for a z-up world, -y of the camera for a level camera):
// the floor normal is searched within 40 degrees of it.
Result<SemanticMap> Interpret(const std::vector<PosedView>& views,
                              const Eigen::Vector3d& up_hint,
                              const InterpretOptions& options = {});

// Loads the capture's views and interprets them at the given poses (one per
// frame of the capture, in order, e.g. ImportReport::poses).
Result<SemanticMap> InterpretCapture(const Capture& capture,
                                     const std::vector<Eigen::Isometry3d>& poses,
                                     const InterpretOptions& options = {});

}  // namespace somkb::mapping
