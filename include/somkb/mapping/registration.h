// SPDX-License-Identifier: BSD-3-Clause
//
// Registration: point-to-plane ICP minimised by Levenberg-Marquardt
// (coarse-to-fine, batched nearest-neighbour search, correspondence
// rejection), feature-based initial guesses for handheld captures, and a pose
// graph over the views solved with Eigen so drift does not accumulate.
#pragma once

#include <Eigen/Geometry>
#include <cstddef>
#include <optional>
#include <vector>

#include "somkb/base/result.h"
#include "somkb/mapping/capture.h"
#include "somkb/mapping/preprocess.h"

namespace somkb::mapping {

// Options of one ICP run per level; distances shrink with the level's voxel.
struct IcpOptions {
  int max_iterations = 30;                    // per level
  double max_correspondence_factor = 3.0;     // max distance = factor * voxel size of the level
  double min_correspondence_distance = 0.01;  // m; floor of that distance
  double max_normal_angle_deg = 45.0;         // reject pairs whose normals disagree more
  double huber_factor = 1.0;                  // Huber threshold = factor * voxel size
  double translation_epsilon = 1e-5;          // m; converged when an update moves less
  double rotation_epsilon = 1e-5;             // rad
  int threads = 1;                            // nearest-neighbour search threads
};

// Quality of one registered pair, measured at the finest level.
struct PairQuality {
  double fitness = 0.0;      // fraction of source points with an inlier correspondence
  double inlier_rmse = 0.0;  // m; RMS point-to-point distance of inliers
  double overlap = 0.0;      // fraction of source points inside the target's frustum
  int iterations = 0;        // total over levels
  bool converged = false;    // an update fell below the epsilons on the last level
};

// The result of registering source onto target.
struct PairResult {
  Eigen::Isometry3d target_from_source = Eigen::Isometry3d::Identity();
  PairQuality quality;
  Eigen::Matrix<double, 6, 6> information = Eigen::Matrix<double, 6, 6>::Zero();  // (rot, trans)
};

// Matched 3-D points (source frame, target frame) that ICP keeps together
// beside its point-to-plane terms, so a wall or a row of fronts cannot let it
// slide away from a feature fit. Weighted as if ICP's correspondences were
// ~100 independent points at 5 mm and each anchor one point at `sigma`.
struct IcpAnchors {
  std::vector<Eigen::Vector3d> source, target;
  double sigma = 0.015;  // m
};

// Point-to-plane ICP with Levenberg-Marquardt, coarse to fine over matching
// levels of source and target (target levels need normals); with anchors,
// their point-to-point terms join the cost (Huber at 2 sigma).
Result<PairResult> RegisterPointToPlane(const std::vector<PointSet>& source_levels,
                                        const std::vector<PointSet>& target_levels,
                                        const std::vector<double>& level_voxels,
                                        const Eigen::Isometry3d& initial_guess,
                                        const IcpOptions& options = {},
                                        const IcpAnchors* anchors = nullptr);

// Fraction of the source points that, moved by target_from_source, fall in the
// target camera's frustum (image bounds, depth range).
double FrustumOverlap(const PointSet& source,
                      const Eigen::Isometry3d& target_from_source,
                      const CameraIntrinsics& camera,
                      double min_depth,
                      double max_depth);

// A rigid fit of ORB matches with depth: the motion and how many matches agree.
struct FeatureFit {
  Eigen::Isometry3d target_from_source = Eigen::Isometry3d::Identity();
  int inliers = 0;
  int matches = 0;  // mutual ratio-test matches RANSAC chose from
  // The inlier matches' 3-D points (source frame, target frame): anchors that
  // keep ICP from sliding along planar structure (IcpAnchors).
  std::vector<Eigen::Vector3d> source_points, target_points;
};

// Mutual ratio-test ORB matches (3-point RANSAC + Umeyama on the inliers);
// nullopt when fewer than min_inliers matches agree.
std::optional<FeatureFit> FitFeatures(const ViewFeatures& source,
                                      const ViewFeatures& target,
                                      int min_inliers = 20,
                                      double inlier_distance = 0.03);

// FitFeatures' motion alone: the initial guess for ICP.
std::optional<Eigen::Isometry3d> FeatureGuess(const ViewFeatures& source,
                                              const ViewFeatures& target,
                                              int min_inliers = 20,
                                              double inlier_distance = 0.03);

// Appearance similarity of two views: mutual ratio-test matches among the
// first max_features descriptors of each (cheap enough to score all pairs).
int AppearanceMatches(const ViewFeatures& a, const ViewFeatures& b, std::size_t max_features);

// One relative-pose measurement between views i and j: T_j ~ T_i * i_from_j.
struct PoseEdge {
  std::size_t i = 0;
  std::size_t j = 0;
  Eigen::Isometry3d i_from_j = Eigen::Isometry3d::Identity();
  Eigen::Matrix<double, 6, 6> information = Eigen::Matrix<double, 6, 6>::Identity();
  bool loop = false;  // not between time neighbours: may be pruned when inconsistent
};

// Options and summary of the pose-graph optimisation.
struct PoseGraphOptions {
  int max_iterations = 20;
  // Loop edges that disagree with the optimised poses by more than this are
  // dropped and the graph solved again (wrong loop closures do not bend the map).
  double prune_translation = 0.05;  // m
  double prune_rotation_deg = 3.0;  // deg
  // Cycle check before solving: a loop must agree with the chain of non-loop
  // edges between its views (when one exists) within a tolerance that grows
  // with the chain's length, as drift does. A loop between two identical
  // cabinets is off by a cabinet's width and fails it whatever its weight.
  bool cycle_check = true;
  double cycle_translation = 0.08;           // m
  double cycle_translation_per_view = 0.01;  // m per chain edge
  double cycle_rotation_deg = 4.0;           // deg
  double cycle_rotation_deg_per_view = 0.4;  // deg per chain edge
  // While solving, a loop whose residual exceeds the prune thresholds is
  // down-weighted (Cauchy-like, 1/s^2 at s times the threshold) so one wrong
  // loop cannot drag the others before it is pruned.
  bool robust_loops = true;
};
// A loop edge the back end removed, and why ("cycle": disagrees with the
// chain between its views; "residual": disagrees with the optimised poses).
struct DroppedEdge {
  std::size_t i = 0;
  std::size_t j = 0;
  const char* reason = "";
  double translation_error = 0.0;  // m, of the edge against the chain / the solution
  double rotation_error_deg = 0.0;
};
struct PoseGraphSummary {
  int iterations = 0;
  double initial_cost = 0.0;
  double final_cost = 0.0;
  int pruned_edges = 0;  // == dropped.size()
  std::vector<DroppedEdge> dropped;
};

// Optimises world_from_view poses (the first stays fixed) against the edges by
// Gauss-Newton on SE(3); wrong loops are removed by the cycle check, weighted
// down by the robust kernel and pruned by their residual (all reported).
Result<PoseGraphSummary> OptimisePoseGraph(std::vector<Eigen::Isometry3d>& poses,
                                           std::vector<PoseEdge>& edges,
                                           const PoseGraphOptions& options = {});

// Absolute trajectory error as TUM defines it: RMSE of translations after the
// least-squares rigid alignment (Horn/Umeyama) of estimate onto truth.
struct TrajectoryError {
  double rmse = 0.0;    // m
  double median = 0.0;  // m
  double max = 0.0;     // m
  std::size_t pairs = 0;
};
Result<TrajectoryError> AbsoluteTrajectoryError(const std::vector<Eigen::Isometry3d>& estimate,
                                                const std::vector<Eigen::Isometry3d>& truth);

}  // namespace somkb::mapping
