// SPDX-License-Identifier: BSD-3-Clause
//
// Objects on support surfaces (SOM+ "objects on counters and tables"): the
// points of every posed view that lie above a support plane of the map,
// inside its hull, from a centimetre up to a height limit, are gathered in
// a world voxel grid, clustered by voxel adjacency (Euclidean clustering at
// the voxel pitch), and each cluster becomes a gravity-aligned box standing
// on its support, classed from its size and shape as a Cup, Bottle,
// DinnerPlate or a generic object.
//
// Thread safety: FindSurfaceObjects is a pure function of its inputs.
#pragma once

#include <Eigen/Geometry>
#include <vector>

#include "somkb/base/result.h"

namespace somkb::mapping {

struct PosedView;
struct SemanticMap;

// What an object on a support is, by its size and shape.
enum class SurfaceObjectClass { kCup, kBottle, kDinnerPlate, kOther };
// KnowRob local names: "Cup", "Bottle", "DinnerPlate", "HumanScaleObject".
const char* SurfaceObjectClassName(SurfaceObjectClass c);

// One object standing on a support plane.
struct SurfaceObject {
  int support = -1;  // index into SemanticMap::planes (a kSupport plane)
  // Centre of the box; z is the map's up, x the footprint's longer axis.
  Eigen::Isometry3d T_world_box = Eigen::Isometry3d::Identity();
  Eigen::Vector3d size = Eigen::Vector3d::Zero();  // m, along the box's x, y, z
  bool round = false;                              // footprint fitted as a circle
  SurfaceObjectClass klass = SurfaceObjectClass::kOther;
  double confidence = 0.0;  // 0..1, of klass
  int voxels = 0;           // occupied voxels of its cluster
  std::vector<int> views;   // views that saw it
};

// Options of FindSurfaceObjects.
struct SurfaceObjectOptions {
  double min_height = 0.012;       // m above the support: below is the support's own noise
  double max_height = 0.40;        // m; taller things are furniture or walls
  double hull_margin = 0.01;       // m; points this far inside the support's hull only
  double wall_clearance = 0.02;    // m; points this close to a non-support plane are its
  double voxel = 0.006;            // m; grid pitch = clustering tolerance
  int min_voxel_points = 2;        // points a voxel needs (lone points are noise)
  int min_cluster_voxels = 12;     // smaller clusters are noise
  int min_views = 2;               // an object is seen in this many views (fewer views: all)
  double min_footprint = 0.02;     // m; narrower clusters are slices of walls, risers, edges
  int pixel_stride = 1;            // every k-th pixel and row of each view
  double max_support_area = 0.15;  // m^2; a support smaller than this standing on a
                                   // larger one is an object's top (a plate), not a support
  Status Validate() const;
};

// Finds the objects on the support planes of `map` (its planes, classes and
// up as Interpret leaves them) in the posed views. Support planes that are
// the top of an object on a larger support are given PlaneClass::kOther.
Result<std::vector<SurfaceObject>> FindSurfaceObjects(const std::vector<PosedView>& views,
                                                      SemanticMap& map,
                                                      const SurfaceObjectOptions& options = {});

}  // namespace somkb::mapping
