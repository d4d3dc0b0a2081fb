// SPDX-License-Identifier: BSD-3-Clause
//
// A ray caster that renders Kinect-like RGB-D frames of a set of primitives.
// It builds a bounding volume hierarchy over the primitives once, then casts
// one ray per pixel (several threads, rows interleaved). Depth follows the
// Kinect's structured-light model: noise and quantisation in disparity, and
// missing readings out of range, at grazing angles, at depth edges and on
// specular surfaces. All noise is a pure function of (seed, pixel), so the
// output is identical whatever the number of threads.
//
// Thread safety: Render() is const and may be called from several threads.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <vector>

#include "somkb/base/result.h"
#include "somkb/mapping/camera.h"
#include "somkb/sim/kitchen_model.h"

namespace somkb::sim {

using mapping::CameraIntrinsics;

// The Kinect depth model. Depth z comes from disparity d = f_ir * baseline / z
// in the IR camera's native pixels (f_ir = 580 px), measured to 1/subpixel
// pixel, whatever the resolution rendered. Following Khoshelham & Elberink (2012),
// "Accuracy and resolution of Kinect depth data for indoor mapping
// applications", Sensors 12(2), the random depth error grows as
// sigma_z = (z^2 / (f_ir * b)) * sigma_d, about 1.4e-3 * z^2 m; Nguyen, Izadi
// and Lovell (2012, 3DIMPVT) measure a similar axial curve and show that it
// rises sharply past ~70 degrees of incidence. Here Gaussian disparity noise
// and the disparity quantisation together give sigma_z = sigma_z_coefficient * z^2.
struct DepthNoiseModel {
  bool enabled = true;                  // false: exact depth, no holes but range and specular
  double sigma_z_coefficient = 1.4e-3;  // sigma_z / z^2, 1/m
  double baseline = 0.075;              // projector-camera baseline, metres
  double ir_focal = 580.0;              // IR camera focal length, native pixels
  int subpixel = 8;                     // disparity resolution is 1/subpixel pixel
  double min_range = 0.45;              // metres; nearer gives no reading
  double max_range = 4.5;               // metres; farther gives no reading
  double max_incidence_deg = 78.0;      // beyond it (grazing) no reading
  double edge_jump = 0.04;              // relative depth jump to a neighbour that drops a pixel
  double rgb_sigma = 1.5;               // colour noise, 8-bit levels
  Status Validate() const;
};

// One rendered view. Images are row-major, top row first.
struct RenderedFrame {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> rgb;       // 3 bytes per pixel, R G B
  std::vector<float> depth;       // metres as the Kinect reports it; 0 = no reading
  std::vector<float> true_depth;  // exact z of the first hit; 0 = nothing hit
  std::vector<int32_t> object;    // Kitchen object index of the first hit; -1 = none
  uint64_t rays = 0;              // rays cast for this frame
};

// The first surface a ray meets.
struct RayHit {
  double t = 0.0;      // distance in units of the ray's direction
  int primitive = -1;  // index into the renderer's primitive list; -1 = miss
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();  // unit, world, facing the ray
};

// Renders views of a fixed set of primitives.
class SceneRenderer {
 public:
  // Builds the hierarchy; `light` is a point light for Lambert shading.
  // InvalidArgument when a primitive has a non-positive size.
  static Result<std::unique_ptr<SceneRenderer>> Create(std::vector<Primitive> primitives,
                                                       const Eigen::Vector3d& light);
  ~SceneRenderer();
  SceneRenderer(const SceneRenderer&) = delete;
  SceneRenderer& operator=(const SceneRenderer&) = delete;

  // Renders the view of a camera whose optical frame (x right, y down,
  // z forward) has pose `camera_in_world`. `seed` selects the noise.
  RenderedFrame Render(const Eigen::Isometry3d& camera_in_world,
                       const CameraIntrinsics& intrinsics,
                       const DepthNoiseModel& noise,
                       uint64_t seed,
                       int threads) const;

  // The first hit of the ray origin + t * direction, t > 1e-6.
  RayHit Cast(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction) const;

  const std::vector<Primitive>& primitives() const;

 private:
  struct Impl;
  explicit SceneRenderer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// The camera pose (optical frame) at `eye` looking at `target`, image up
// towards world +z.
Eigen::Isometry3d LookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target);

}  // namespace somkb::sim
