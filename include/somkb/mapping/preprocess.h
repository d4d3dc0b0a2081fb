// SPDX-License-Identifier: BSD-3-Clause
//
// Preprocessing of one view (PCL inside): depth to cloud, voxel downsampling,
// statistical outlier removal, normals oriented to the camera, optional
// Moving Least Squares smoothing, and the coarse levels ICP runs on.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

#include "somkb/base/result.h"
#include "somkb/mapping/capture.h"

namespace somkb::mapping {

// Points with optional per-point normals and colours (same length when present).
struct PointSet {
  std::vector<Eigen::Vector3f> points;
  std::vector<Eigen::Vector3f> normals;
  std::vector<std::array<std::uint8_t, 3>> colors;
  std::size_t size() const { return points.size(); }
  bool has_normals() const { return !normals.empty(); }
  bool has_colors() const { return !colors.empty(); }
};

// Options of Preprocess; the defaults suit Kinect-like views 0.5-5 m away.
struct PreprocessOptions {
  double min_depth = 0.3;       // m; closer points are dropped
  double max_depth = 4.5;       // m; Kinect depth beyond ~4.5 m is too noisy
  double voxel_size = 0.01;     // m; the fine level (merged cloud)
  int outlier_neighbours = 16;  // statistical outlier removal: k (0 = off)
  double outlier_stddev = 2.0;  //   and the threshold in standard deviations
  int normal_neighbours = 16;   // normals: k nearest neighbours on the fine level
  double mls_radius = 0.0;      // m; Moving Least Squares radius (0 = off: Poisson smooths later)
  std::vector<double> icp_levels = {0.04, 0.02};  // m; voxel sizes of the ICP levels, coarse first
  bool features = true;  // ORB keypoints for handheld odometry (RGB-D frames only)
  int threads = 2;       // for normals and MLS
  // Returns an error naming the first bad field.
  Status Validate() const;
};

// ORB keypoints with valid depth: 3-D positions (camera frame) and 256-bit descriptors.
struct ViewFeatures {
  std::vector<Eigen::Vector3f> points;
  std::vector<std::array<std::uint8_t, 32>> descriptors;
};

// A view reduced to what mapping keeps: the fine cloud and the ICP levels.
struct ProcessedView {
  FrameInfo info;
  std::size_t raw_points = 0;    // finite points in the input view
  PointSet fine;                 // voxel_size grid, normals (toward the camera), colours
  std::vector<PointSet> levels;  // icp_levels, coarse first, with normals
  ViewFeatures features;
};

// Runs the preprocessing chain on one view; the view may be dropped afterwards.
Result<ProcessedView> Preprocess(const View& view, const PreprocessOptions& options);

// Voxel-grid average of a point set (PCL VoxelGrid); normals renormalised.
PointSet VoxelDownsample(const PointSet& in, double voxel_size);

// Statistical outlier removal (PCL); keeps normals and colours of the survivors.
PointSet RemoveStatisticalOutliers(const PointSet& in, int k, double stddev);

// Normals by PCA over k neighbours (PCL NormalEstimationOMP), flipped toward `viewpoint`.
void EstimateNormals(PointSet& cloud, int k, const Eigen::Vector3f& viewpoint, int threads);

// Moving Least Squares smoothing (PCL, polynomial order 2) of the points.
PointSet SmoothMls(const PointSet& in, double radius, int threads);

// ORB features of an RGB-D view with depth (OpenCV); empty for non-RGB-D views.
ViewFeatures ExtractFeatures(const View& view, int max_features = 1000);

}  // namespace somkb::mapping
