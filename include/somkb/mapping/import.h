// SPDX-License-Identifier: BSD-3-Clause
//
// Batch import of a capture: read the views one at a time, preprocess them,
// register them (sequential ICP from the pose guess or from features, then
// ICP between overlapping views and a pose-graph optimisation), and write the
// merged cloud and trajectory. Recording into the knowledge base is done by
// the caller from the returned report (see import_kb.h).
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "somkb/base/result.h"
#include "somkb/mapping/capture.h"
#include "somkb/mapping/interpret.h"
#include "somkb/mapping/mesh.h"
#include "somkb/mapping/preprocess.h"
#include "somkb/mapping/registration.h"

namespace somkb::mapping {

// Progress of an import: called after every unit of work of a stage.
struct ImportProgress {
  std::string stage;  // "preprocess", "odometry", "loops", "pose graph", "merge", "interpret",
                      // "mesh ...", "write"
  std::size_t done = 0;
  std::size_t total = 0;
  double elapsed_s = 0.0;  // since the import started
};
using ProgressCallback = std::function<void(const ImportProgress&)>;

// Options of ImportCapture.
struct ImportOptions {
  CaptureOptions capture;
  PreprocessOptions preprocess;
  IcpOptions icp;
  PoseGraphOptions pose_graph;
  bool skip_bad = false;               // skip views that fail to load, else fail before writing
  bool use_pose_guess = true;          // odometry/VIEWPOINT as the initial guess when present
  bool loop_closure = true;            // ICP between overlapping non-neighbours + pose graph
  double min_loop_overlap = 0.3;       // frustum overlap to try a pair
  int max_loops_per_view = 3;          // best-overlapping earlier views tried per view
  double min_pair_fitness = 0.3;       // pairs below are not trusted
  double max_pair_rmse = 0.03;         // m; pairs above are not trusted
  double max_guess_correction = 0.05;  // m; with a pose guess, ICP may move it this much per step
  double max_guess_correction_deg = 3.0;  //   and this much rotation (loops: twice both)
  // How far the pose guess (odometry) between consecutive views can be off,
  // which weighs its edges in the pose graph (and loop_gate_sigmas): a per-step
  // noise plus a drift that grows with the step's travel, so a base move
  // between sweeps (1-2 m, centimetres of drift) gets a loose edge and a head
  // turn a tight one. Yaw and horizontal translation are about the guess's
  // world z axis. The defaults fit a PR2-like base and the simulator's
  // odometry (2 mm / 0.1 deg per frame, 5 cm / 5 deg over a run).
  double odom_sigma = 0.003;          // m per step, horizontal
  double odom_sigma_deg = 0.15;       // deg per step, yaw
  double odom_drift_per_m = 0.04;     // m of extra sigma per m travelled
  double odom_drift_deg_per_m = 1.0;  // deg of extra yaw sigma per m travelled
  // A ground robot's odometry in a z-up world does not drift in height, roll
  // or pitch (the simulator's is exact there): those get these tight sigmas.
  // <= 0 = the horizontal/yaw ones (odometry that is not planar, e.g. a
  // handheld tracker).
  double odom_vertical_sigma = 0.001;  // m
  double odom_tilt_sigma_deg = 0.05;   // deg
  // When > 0, a loop may also correct its chained guess by this many sigmas
  // of the odometry accumulated between its views (after a base move the
  // guess can be off by more than the fixed gate of 2 x max_guess_correction).
  // Off by default: it also admits loops ICP slid along repeated fronts (sim60 seed 1
  // ATE 6.1 -> 9.4 mm, seed 2 27.3 -> 9.6 mm).
  double loop_gate_sigmas = 0.0;
  // The same for appearance loops alone (> 0 = on): their ICP starts from a
  // feature fit and must stay near it, so they are no slides along fronts,
  // and after a base move they are what can correct the chain.
  double appearance_gate_sigmas = 0.0;
  // Robust registration (issue 15). A step whose ICP is unconvincing tries
  // more hypotheses (ORB features with RANSAC, constant velocity, the
  // previous pose; the best by fitness and RMSE is kept), then registers onto
  // up to max_skip views back; a view nothing registers is reported in
  // ImportReport::unregistered (attached later by a loop if one verifies),
  // never chained on as if it had not moved; the largest group of views
  // registered to each other anchors the map. Off = the single-hypothesis
  // chain of before (for comparison).
  bool feature_hypotheses = true;
  int max_skip = 3;
  // Loops by appearance as well as frustum overlap: each view's best
  // appearance_candidates earlier views by ORB matches (at least
  // min_appearance_matches among their first 300 descriptors), verified by a
  // feature fit with min_loop_feature_inliers, then ICP.
  bool appearance_loops = true;
  int appearance_candidates = 2;
  int min_appearance_matches = 12;
  int min_loop_feature_inliers = 12;
  // Feature fits as step hypotheses need this many RANSAC inliers; ICP from
  // them is anchored by the inliers. Without a pose guess, a step result that
  // breaks up a fit of at least min_feature_support inliers (keeps fewer than
  // half within 5 cm) has slid along planar structure and is refused.
  int min_step_feature_inliers = 5;
  int min_feature_support = 8;
  double merge_voxel = 0.01;  // m; voxel of the merged cloud
  // Interpretation after registration (interpret.h): planes, room frame,
  // fronts, handles, cabinets at the registered poses. RGB-D captures only
  // (PCD folders' views are organised too and are interpreted as well).
  bool interpret = true;
  InterpretOptions interpretation;
  // The mesh stage after registration (mesh.h): Poisson surface of the merged
  // cloud trimmed by the views' depth, decimated, textured from their colour,
  // written as mesh.glb, mesh.obj (+ .mtl, mesh_atlas.png) and mesh.ply.
  bool mesh = false;
  MeshOptions meshing;
  std::string out_dir;        // where files go; empty = nothing written
  ProgressCallback progress;  // optional
};

// One registered pair as reported.
struct ImportPair {
  std::size_t source = 0;
  std::size_t target = 0;
  bool loop = false;
  bool accepted = false;
  PairQuality quality;
};

// What an import produced.
struct ImportReport {
  std::string capture_dir;
  CaptureKind kind = CaptureKind::kTum;
  CameraIntrinsics intrinsics;
  std::string intrinsics_source;         // "camera.json", "TUM freiburg1 default"...
  std::vector<FrameInfo> frames;         // the views kept (skipped ones removed)
  std::vector<Eigen::Isometry3d> poses;  // estimated world_from_camera, one per kept frame
  std::vector<ImportPair> pairs;
  std::vector<std::string> skipped;  // "file: reason" of views skipped by --skip-bad
  // Views no step or loop registered to the map (index into frames): their
  // poses are only a prediction, and they are left out of the merged cloud
  // and the map. The map is anchored on the largest group of views registered
  // to each other (not necessarily the one holding view 0, which may be a
  // blank wall); smaller groups are unregistered too and listed, each in
  // view order, in detached_groups (groups of one are not).
  std::vector<std::size_t> unregistered;
  std::vector<std::vector<std::size_t>> detached_groups;
  PoseGraphSummary pose_graph;
  std::size_t raw_points = 0;
  std::size_t merged_points = 0;
  std::vector<std::string> written;  // files written to out_dir
  double seconds = 0.0;
  // The interpreted map when options.interpret (world = the trajectory's frame).
  std::optional<SemanticMap> map;
  // The map's mesh when options.mesh (files in mesh->files when written).
  std::optional<MeshOutcome> mesh;
  // ATE of the estimate and of the pose guess against the truth, when both exist (m; < 0 = n/a).
  double ate_rmse = -1.0;
  double guess_ate_rmse = -1.0;
};

// Runs the whole import. Nothing is written unless every stage succeeded.
Result<ImportReport> ImportCapture(const std::string& capture_dir, const ImportOptions& options);

// The registration stages of ImportCapture alone (odometry chain, loop pairs,
// pose graph, ATE when there is a truth) on views preprocessed with
// options.preprocess: fills report.frames, pairs, poses, pose_graph and the
// ATE fields. For drivers that compare registration settings on one capture
// without preprocessing it again.
Status RegisterViews(const std::vector<ProcessedView>& views,
                     const CameraIntrinsics& intrinsics,
                     const ImportOptions& options,
                     ImportReport& report);

// Writes a point set as binary little-endian PLY / binary PCD (x y z, normals, rgb).
Status WritePly(const std::string& path, const PointSet& cloud);
Status WritePcd(const std::string& path, const PointSet& cloud);

}  // namespace somkb::mapping
