// SPDX-License-Identifier: BSD-3-Clause
//
// The simulator's truth.json (src/sim/simulator.cc TruthJson) as the
// evaluators read it: one reader, so that the fronts, handles, cabinets and
// objects on supports are all taken from the file the same way, and a bad
// file is reported by its field. Internal to the mapping module.
#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "somkb/base/result.h"

namespace somkb::mapping::truth {

// One entry of "objects": an axis-aligned box (the simulator's truth boxes
// bound the object's primitives in the world frame).
struct Object {
  std::string id;
  std::string klass;         // KnowRob local name, e.g. "Drawer"
  std::string parent;        // id of the parent object, empty for none
  std::string parent_class;  // the parent's class, empty for none
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  Eigen::Vector3d dimensions = Eigen::Vector3d::Zero();  // m, along the pose's x, y, z
};

// One entry of "handles".
struct Handle {
  std::string id;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  bool specular = false;
};

struct SimTruth {
  std::vector<Object> objects;
  std::vector<Handle> handles;
};

// Reads truth.json at `path`: IOError when it cannot be read, Corruption
// naming the file and the field (e.g. "objects[3].pose.position") otherwise.
Result<SimTruth> ReadSimTruth(const std::string& path);

}  // namespace somkb::mapping::truth
