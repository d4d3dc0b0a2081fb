// SPDX-License-Identifier: BSD-3-Clause
//
// Opening episodes (SOM+, Pangercic et al. 2012, active validation): a closed
// and an opened RGB-D view from one viewpoint and the handle's trajectory.
// The joint is learnt from the trajectory; the opened view is registered to
// the closed one on the static scene (temporal difference registration); the
// closed view's points that are gone in the opened view and that the learnt
// motion carries onto the opened scene form the front, measured from their
// extent in the front plane.
// Thread safety: ProcessEpisode is pure and may run concurrently.
#pragma once

#include <Eigen/Geometry>
#include <string>

#include "somkb/base/result.h"
#include "somkb/mapping/articulation.h"
#include "somkb/mapping/registration.h"

namespace somkb::mapping {

// Options of ProcessEpisode.
struct EpisodeOptions {
  double moved_distance_m = 0.005;  // a point moved when farther than this from the closed scene
  double depth_noise_sigmas = 3.0;  // ... and farther than this many sigma_z(z) of Kinect noise
  double depth_noise_coefficient = 1.4e-3;  // sigma_z / z^2, 1/m (Kinect)
  double back_projection_m =
      0.03;  // moved back by the joint, a front point lies this close to
             // the closed scene (a door's inner face is its thickness behind)
  double cluster_distance_m = 0.02;        // moving points closer than this are one cluster
  int pixel_stride = 1;                    // every k-th pixel of the opened view is differenced
  double registration_voxel_m = 0.02;      // finest ICP level of the two views
  int registration_iterations = 10;        // ICP iterations per level
  double max_registration_step_m = 0.05;   // ICP's correction of the camera poses is kept
  double max_registration_step_deg = 3.0;  //   up to these (larger: ICP followed the part)
  int front_pixel_stride = 1;              // every k-th pixel of the closed view, for the front
  double front_layer_m = 0.01;      // front points lie this close to the front's median plane
  double hinge_tolerance_m = 0.01;  // a door's front reaches at most this far past its hinge
  bool register_views = true;       // ICP of opened onto closed (false: trust the camera poses)
  ArticulationOptions articulation;
  // Returns an error naming the first bad field.
  Status Validate() const;
};

// The front of the part that moved, in the map frame, closed.
struct MeasuredFront {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();        // m; centre of the front's rectangle
  Eigen::Vector3d normal = Eigen::Vector3d::UnitY();       // unit, outward (the way it opens)
  Eigen::Vector3d width_axis = Eigen::Vector3d::UnitX();   // unit, normal x height_axis (the left
                                                           // of someone facing the front)
  Eigen::Vector3d height_axis = Eigen::Vector3d::UnitZ();  // unit, up in the front plane
  double width_m = 0.0;
  double height_m = 0.0;
  double depth_m = 0.0;    // drawers: the opened box's extent behind the front; 0 if unseen
  std::string hinge_side;  // doors: "left", "right", "top", "bottom" (seen from the front)
  int points = 0;          // front points measured
  // False when the opened front reaches the image border: the view cut it,
  // so width, height and centre are those of the part seen, not of the front.
  bool complete = false;
  // The front's pose: x = width_axis, y = normal, z = height_axis.
  Eigen::Isometry3d T_map_front() const;
};

// What one episode gave.
struct EpisodeResult {
  std::string dir;                      // the episode folder
  std::string part_id;                  // the folder's name (the simulator names it after the part)
  ArticulationModel joint;              // learnt from handle_trajectory.txt (map frame)
  std::vector<StampedPose> trajectory;  // the handle trajectory as read
  MeasuredFront front;
  Eigen::Isometry3d T_closed_opened = Eigen::Isometry3d::Identity();  // registration result
  double registration_fitness = 0.0;   // ICP inlier fraction (0 when not registered)
  bool registration_rejected = false;  // ICP moved the camera too far; the poses were kept
  int moved_points = 0;                // points of the opened view that moved
  int cluster_points = 0;              // of them, in the largest cluster
  double seconds = 0.0;                // wall time of ProcessEpisode
  double read_seconds = 0.0;           // of it, the trajectory, learning and both views read
  double register_seconds = 0.0;       // of it, preprocessing and ICP of the two views
  double cpu_seconds = 0.0;            // CPU time of ProcessEpisode's threads (process clock)
};

// Reads an episode folder (rgb/, depth/, rgb.txt, depth.txt, groundtruth.txt
// with both camera poses, camera.json, handle_trajectory.txt; episode.json is
// never read) and measures its joint and front. Errors name the file at fault;
// FailedPrecondition when nothing moved between the two views.
Result<EpisodeResult> ProcessEpisode(const std::string& dir, const EpisodeOptions& options = {});

}  // namespace somkb::mapping
