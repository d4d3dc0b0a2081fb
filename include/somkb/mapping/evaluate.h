// SPDX-License-Identifier: BSD-3-Clause
//
// Scores an interpreted map (interpret.h) against the simulator's truth.json:
// built fronts and handles are matched to the truth by position and
// rectangle overlap after the map is aligned to the truth through the
// trajectory, and recall, precision, size and position errors and class
// accuracy are counted.
//
// Thread safety: pure functions.
#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "somkb/base/result.h"
#include "somkb/mapping/interpret.h"

namespace somkb::mapping {

// Figures of one map against one truth.
struct InterpretScore {
  int truth_fronts = 0, built_fronts = 0, matched_fronts = 0;
  int truth_handles = 0, built_handles = 0, matched_handles = 0;
  int truth_specular = 0, matched_specular = 0;  // specular handles alone
  int built_specular = 0, false_specular = 0;
  int class_right = 0;                         // matched fronts whose class is the truth's
  std::vector<double> front_size_errors;       // m; |width| and |height| errors of matched fronts
  std::vector<double> front_position_errors;   // m; centre distance of matched fronts
  std::vector<double> handle_position_errors;  // m; of matched handles
  int confusion[3][3] = {};                    // [truth class][built class], FrontClass order
  int cabinets = 0;                            // built cabinet boxes
  int truth_cabinets = 0;  // truth bodies that hold fronts (cupboards, appliances)
  int matched_cabinets = 0;
  // m; |built - true| width, height and depth of matched cabinets, the truth
  // box measured along the built box's axes (the built box spans its fronts
  // and reaches back to the wall; the truth's includes plinth and carcass).
  std::vector<double> cabinet_size_errors[3];
  std::vector<double> cabinet_position_errors;  // m; box-centre distance of matched cabinets
};

// The rigid motion that best maps the estimated camera poses onto the
// truth's (rotations averaged, then positions): T_truth_world.
Result<Eigen::Isometry3d> AlignTrajectory(const std::vector<Eigen::Isometry3d>& estimate,
                                          const std::vector<Eigen::Isometry3d>& truth);

// Scores `map` (its world frame mapped into the truth's by T_truth_world)
// against truth.json at `truth_path`: fronts, handles and cabinet boxes
// (IOError/Corruption naming the file and the field).
Result<InterpretScore> EvaluateInterpretation(const SemanticMap& map,
                                              const std::string& truth_path,
                                              const Eigen::Isometry3d& T_truth_world);

// Median (0 for none) and max of a list of errors.
double MedianOf(std::vector<double> v);
double MaxOf(const std::vector<double>& v);

}  // namespace somkb::mapping
