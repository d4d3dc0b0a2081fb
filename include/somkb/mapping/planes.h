// SPDX-License-Identifier: BSD-3-Clause
//
// Plane segmentation of one organised RGB-D view in the style of CAPE
// (Proença & Gao 2018): the depth image is cut into square cells, each cell
// gets a plane by PCA of its points' moments, planar cells are grown into
// regions over the cell grid, and the pixels of non-planar cells along a
// region's border are given to the region they lie on. Linear in the pixels
// and free of random sampling, so it is fast and repeatable.
//
// Thread safety: SegmentPlanes is a pure function.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "somkb/base/result.h"
#include "somkb/mapping/capture.h"

namespace somkb::mapping {

// First and second moments of a point set: planes are fitted from these and
// they move to another frame exactly (Transformed), so views can be merged
// without their points.
struct PointMoments {
  double n = 0;                                     // points
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();    // sum of p
  Eigen::Matrix3d outer = Eigen::Matrix3d::Zero();  // sum of p p^T
  void Add(const Eigen::Vector3d& p);
  void Add(const PointMoments& o);
  Eigen::Vector3d Mean() const { return sum / std::max(n, 1.0); }
  Eigen::Matrix3d Covariance() const;
  // The moments of the same points moved by T.
  PointMoments Transformed(const Eigen::Isometry3d& T) const;
};

// A least-squares plane n.p + d = 0 (|n| = 1) with its smallest eigenvalue
// (the mean squared distance to the plane, m^2) and curvature ratio.
struct PlaneFit {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double d = 0.0;
  double mse = 0.0;        // m^2
  double curvature = 0.0;  // smallest / sum of eigenvalues
};
PlaneFit FitPlane(const PointMoments& m);

// Options of SegmentPlanes; the defaults suit a 640x480 Kinect view.
struct PlaneSegmentOptions {
  int cell = 10;                      // px; cell edge
  double min_valid_fraction = 0.6;    // of a cell's pixels with depth, to fit it
  double sigma_coefficient = 1.4e-3;  // Kinect sigma_z / z^2 (1/m)
  double sigma_floor = 0.002;         // m; added to sigma_z (quantisation, calibration)
  double max_cell_sigmas = 3.0;       // a cell is planar when its RMS distance < this x sigma(z)
  double max_angle_deg = 12.0;        // cells join a region within this angle of its normal
  double max_offset_sigmas = 4.0;     //   and within this x sigma(z) of its plane
  int min_cells = 6;                  // smaller regions are dropped
  double max_depth = 4.5;             // m; farther points are ignored
  Status Validate() const;
};

// One plane of a view, in the camera frame.
struct ViewPlane {
  PlaneFit fit;          // normal oriented toward the camera
  PointMoments moments;  // of its pixels' points
  int pixels = 0;        // pixels labelled with it
  int cells = 0;         // planar cells grown into it
};

// The planes of a view and the label image (plane index per pixel, -1 none).
struct PlaneSegmentation {
  int width = 0;
  int height = 0;
  std::vector<ViewPlane> planes;  // largest first
  std::vector<int> labels;        // width*height
};

// Segments an organised view (InvalidArgument when it is not organised or
// the options are bad).
Result<PlaneSegmentation> SegmentPlanes(const View& view, const PlaneSegmentOptions& options = {});

}  // namespace somkb::mapping
