// SPDX-License-Identifier: BSD-3-Clause
//
// Articulation learning (Sturm, Stachniss, Burgard, JAIR 2011): from the noisy
// trajectory of a handle while a door or drawer opens, fit a rigid, a
// prismatic (line) and a revolute (circle) model robustly (sample consensus,
// then Levenberg-Marquardt on the inliers) and choose the one of lowest BIC.
// Eigen only. Thread safety: the functions are pure and may run concurrently.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "somkb/base/result.h"
#include "somkb/base/status.h"
#include "somkb/mapping/capture.h"

namespace somkb::mapping {

// The kinematic models the learner tells apart.
enum class JointModelType { kRigid, kPrismatic, kRevolute };

// "rigid", "prismatic", "revolute".
const char* JointModelTypeName(JointModelType type);

// One observation of the handle: a position, and its orientation when the
// tracker gives one (the orientation then weighs in the choice of model).
struct TrajectorySample {
  double timestamp = 0.0;                              // s
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // m, in the trajectory's frame
  std::optional<Eigen::Quaterniond> orientation;       // all samples have one or none do
};

// Options of LearnArticulation. The noise levels are the tracker's (the
// simulator's handle trajectories: 5 mm, 0.5 degrees); the likelihood of each
// model is a Gaussian of these sigmas, truncated at gate_sigmas so that an
// outlier costs every model the same.
struct ArticulationOptions {
  double position_sigma_m = 0.005;       // per-axis position noise
  double orientation_sigma_rad = 0.015;  // rotation noise (about 0.9 degrees)
  double gate_sigmas = 3.5;              // a residual beyond gate_sigmas * sigma is an outlier
  int ransac_iterations = 60;            // most hypotheses per model (fewer once 99.9% sure)
  std::uint64_t seed = 1;                // sample consensus is deterministic for a seed
  // Returns an error naming the first bad field.
  Status Validate() const;
};

// How one model explains the trajectory.
struct ModelEvidence {
  bool fitted = false;          // false when the model could not be fitted (too few inliers)
  double log_likelihood = 0.0;  // truncated Gaussian, all samples
  int parameters = 0;           // model parameters + one configuration per sample if it moves
  double bic = 0.0;             // -2 log L + parameters * log(n); lower is better
  double rms_m = 0.0;           // position residual RMS over inliers
  int inliers = 0;
};

// The learnt model. Configurations q are measured from the first (earliest)
// sample: metres along `axis` (prismatic) or radians about `axis`
// (revolute, right-handed), with the axis signed so that opening is positive.
struct ArticulationModel {
  JointModelType type = JointModelType::kRigid;
  Eigen::Vector3d axis =
      Eigen::Vector3d::UnitX();  // unit; prismatic: motion direction; revolute: hinge
  Eigen::Vector3d origin =
      Eigen::Vector3d::Zero();  // revolute: circle centre on the hinge;
                                // prismatic and rigid: the first sample's point on the model
  double radius_m = 0.0;        // revolute: handle's distance from the hinge; else 0
  double lower = 0.0;           // m or rad; the smallest configuration of an inlier (<= 0)
  double upper = 0.0;           // m or rad; the largest (the opened range is upper - lower)
  double rms_m = 0.0;           // position residual RMS of the chosen model over its inliers
  int inliers = 0;              // samples within the gate of the chosen model
  int samples = 0;              // samples given
  std::vector<bool> inlier;     // per sample, in time order
  Eigen::Vector3d start =
      Eigen::Vector3d::Zero();  // the first sample's position projected on the model
  std::optional<Eigen::Quaterniond>
      start_orientation;  // the handle's orientation at q = 0 (poses only)
  ModelEvidence rigid, prismatic, revolute;

  // The handle's position at configuration q along the model.
  Eigen::Vector3d PositionAt(double q) const;
  // The handle's pose at q (identity rotation when no orientation was given).
  Eigen::Isometry3d PoseAt(double q) const;
  // The configuration of the model point nearest to p.
  double ConfigurationOf(const Eigen::Vector3d& p) const;
};

// Learns the model of a trajectory (any order; sorted by time inside).
// InvalidArgument when there are fewer than 3 samples, a sample is not finite
// (the error names its index), only some samples have an orientation, or the
// options are invalid. A trajectory that does not move is `rigid`.
Result<ArticulationModel> LearnArticulation(std::vector<TrajectorySample> samples,
                                            const ArticulationOptions& options = {});

// The samples of a TUM trajectory (positions and orientations).
std::vector<TrajectorySample> SamplesFromPoses(const std::vector<StampedPose>& poses);

// The model as one JSON object (type, axis, origin, radius, lower, upper, rms,
// inliers, and each model's evidence); for `somkb articulation --format json`.
std::string ArticulationModelJson(const ArticulationModel& model);

// The model as a few lines of text for people.
std::string ArticulationModelText(const ArticulationModel& model);

}  // namespace somkb::mapping
