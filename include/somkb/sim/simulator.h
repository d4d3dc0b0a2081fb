// SPDX-License-Identifier: BSD-3-Clause
//
// The kitchen capture simulator: generates a procedural kitchen, renders a
// Kinect RGB-D sequence of it along a robot head sweep or a handheld walk,
// and writes a capture folder in the TUM RGB-D layout with ground truth:
//
//   rgb/<t>.png  depth/<t>.png   8-bit RGB; 16-bit depth * 5000 (0 = none)
//   rgb.txt depth.txt            TUM lists "t file"
//   groundtruth.txt              TUM trajectory "t tx ty tz qx qy qz qw", camera in world
//   odometry.txt                 the robot's pose guess, same format, with drift and noise
//   camera.json                  {"fx","fy","cx","cy","width","height","depth_scale":5000}
//   truth.json                   objects, joints and handles (below)
//   interactions/<id>/           opening episodes: closed and opened frames from one
//                                viewpoint (same TUM layout), handle_trajectory.txt (TUM,
//                                10 Hz, noisy), handle_trajectory_truth.txt, episode.json
//
// truth.json: {"namespace": KnowRob's IRI prefix, "seed", "room": {"size"},
// "objects": [{"id", "class" (KnowRob local name: Cupboard, Drawer, Door,
// Handle, Refrigerator, Oven, Dishwasher, Sink, CounterTop, KitchenTable, Cup,
// DinnerPlate, Bottle, WallOfAConstruction, ...), "pose": {"position",
// "orientation": [qx,qy,qz,qw]} (centre of its box), "dimensions" (full
// extents), "parent", "parts", "joint"}], "joints": [{"id", "class"
// (HingedJoint, PrismaticJoint, FixedJoint), "type" (revolute, prismatic,
// fixed), "parent", "child", "axis", "origin", "limits": {"lower","upper"}}],
// "handles": [{"id", "kind" (bar, knob), "orientation", "attached_to",
// "pose", "size", "specular"}]}. World frame, metres; every joint is closed
// (q = 0) in the main sequence. Camera poses are the optical frame (x right,
// y down, z forward) in the world (z up).
//
// The same options give identical bytes: no clock, fixed PNG settings, and
// all randomness drawn from the seed.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "somkb/base/result.h"
#include "somkb/base/status.h"
#include "somkb/sim/kitchen_model.h"
#include "somkb/sim/renderer.h"

namespace somkb::sim {

// How the camera moves through the kitchen.
enum class CameraPathKind {
  kSweep,     // PR2-like: head pan/tilt sweeps from a few base poses before the counter
  kHandheld,  // a person walking along the counter with a handheld Kinect
};

// Everything `somkb simulate` can be told. Validate() names the first bad knob.
struct SimulatorOptions {
  KitchenOptions kitchen;
  CameraIntrinsics intrinsics;
  DepthNoiseModel noise;
  int frames = 60;
  CameraPathKind path = CameraPathKind::kSweep;
  std::string out;                  // capture folder; created if missing
  bool overwrite = false;           // replace a previous capture in `out`
  double odom_drift = 0.05;         // metres of accumulated odometry drift over the run
  double odom_drift_deg = 5.0;      // degrees of accumulated yaw drift over the run
  double odom_noise = 0.002;        // metres, per-frame random walk of the odometry
  double odom_noise_deg = 0.1;      // degrees, per-frame random walk of the odometry
  int interactions = 3;             // opening episodes to write (0 = none)
  double trajectory_noise = 0.005;  // metres, noise of the recorded handle trajectory
  int threads = 2;                  // render threads
  int png_compression = 3;          // zlib level 0..9 (fixed, for identical bytes)
  Status Validate() const;
};

// One view of the capture.
struct CapturePose {
  double stamp = 0.0;                                                 // seconds
  Eigen::Isometry3d camera_in_world = Eigen::Isometry3d::Identity();  // truth
  Eigen::Isometry3d odometry = Eigen::Isometry3d::Identity();         // the robot's guess
};

// What a run wrote, for the caller's report.
struct CaptureSummary {
  int frames = 0;
  int interactions = 0;
  uint64_t bytes = 0;        // all files written
  uint64_t frame_bytes = 0;  // rgb + depth PNGs of the main sequence
  uint64_t rays = 0;
  double render_seconds = 0;  // wall time spent rendering (not in any file)
  double write_seconds = 0;   // wall time spent encoding and writing
  std::vector<std::string> interaction_ids;
};

// The camera path with its odometry, from the options' seed.
std::vector<CapturePose> MakeCameraPath(const Kitchen& kitchen, const SimulatorOptions& options);

// Checks that `out` can take a capture without writing anything.
Status CheckOutputFolder(const std::string& out, bool overwrite);

// Generates, renders and writes the capture. Every knob and the output
// folder are checked before the first file is written.
Result<CaptureSummary> SimulateCapture(const SimulatorOptions& options);

// The truth.json document of a kitchen (also written by SimulateCapture).
std::string TruthJson(const Kitchen& kitchen);

// Formats a pose as a TUM trajectory line "t tx ty tz qx qy qz qw".
std::string TumLine(double stamp, const Eigen::Isometry3d& pose);

}  // namespace somkb::sim
