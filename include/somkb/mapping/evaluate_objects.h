// SPDX-License-Identifier: BSD-3-Clause
//
// Scores the objects an interpretation found on support surfaces
// (surface_objects.h) against the simulator's truth.json: the truth's items
// standing on a counter top or a table (cups, plates, bottles) are matched
// to the built objects by footprint-centre distance after the map is
// aligned to the truth, and recall by class, class accuracy, precision and
// position errors are counted.
//
// Thread safety: pure function.
#pragma once

#include <Eigen/Geometry>
#include <map>
#include <string>
#include <vector>

#include "somkb/base/result.h"
#include "somkb/mapping/interpret.h"

namespace somkb::mapping {

// Figures of the objects of one map against one truth.
struct ObjectScore {
  struct PerClass {
    int truth = 0;  // items of the class on supports
    int found = 0;  // matched to a built object of any class
    int right = 0;  // matched to a built object of this class
    int built = 0;  // built objects given this class
  };
  std::map<std::string, PerClass> classes;  // KnowRob local names (truth's and built)
  int truth = 0, built = 0, matched = 0, right = 0;
  std::vector<double> position_errors;  // m; box-centre distance of matched objects
  std::vector<double> height_errors;    // m; |built - true height| of matched objects
};

// Scores map.objects (world frame mapped into the truth's by T_truth_world)
// against truth.json at `truth_path`; a built object matches the nearest
// unmatched truth item whose footprint centre is within `max_distance` m.
// IOError/Corruption name the file.
Result<ObjectScore> EvaluateObjects(const SemanticMap& map,
                                    const std::string& truth_path,
                                    const Eigen::Isometry3d& T_truth_world,
                                    double max_distance = 0.06);

}  // namespace somkb::mapping
