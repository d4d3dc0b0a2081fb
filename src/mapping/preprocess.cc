// SPDX-License-Identifier: BSD-3-Clause
//
// Preprocessing with PCL: the only translation unit of the pipeline that
// includes PCL's filters, features and surface headers (they are slow to
// compile). Normals of organised views come from integral images (fast,
// before downsampling); unorganised views get PCA normals over k neighbours.
#include "somkb/mapping/preprocess.h"

#include <pcl/features/integral_image_normal.h>
#include <pcl/features/normal_3d_omp.h>
#include <pcl/filters/statistical_outlier_removal.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/surface/mls.h>

#include <cmath>
#include <limits>

namespace somkb::mapping {
namespace {

using PclPoint = pcl::PointXYZRGBNormal;
using PclCloud = pcl::PointCloud<PclPoint>;

PclCloud::Ptr ToPcl(const PointSet& in) {
  auto out = std::make_shared<PclCloud>();
  out->resize(in.size());
  for (std::size_t i = 0; i < in.size(); ++i) {
    PclPoint& p = (*out)[i];
    p.x = in.points[i].x();
    p.y = in.points[i].y();
    p.z = in.points[i].z();
    if (in.has_normals()) {
      p.normal_x = in.normals[i].x();
      p.normal_y = in.normals[i].y();
      p.normal_z = in.normals[i].z();
    } else {
      p.normal_x = p.normal_y = p.normal_z = 0.f;
    }
    p.curvature = 0.f;
    if (in.has_colors()) {
      p.r = in.colors[i][0];
      p.g = in.colors[i][1];
      p.b = in.colors[i][2];
    } else {
      p.r = p.g = p.b = 0;
    }
    p.a = 255;
  }
  out->width = static_cast<std::uint32_t>(in.size());
  out->height = 1;
  out->is_dense = true;
  return out;
}

PointSet FromPcl(const PclCloud& in, bool normals, bool colors) {
  PointSet out;
  out.points.reserve(in.size());
  if (normals) out.normals.reserve(in.size());
  if (colors) out.colors.reserve(in.size());
  for (const auto& p : in) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) continue;
    Eigen::Vector3f n(p.normal_x, p.normal_y, p.normal_z);
    if (normals) {
      const float len = n.norm();
      if (!(len > 1e-6f) || !std::isfinite(len))
        continue;  // a point without a normal is useless to ICP
      out.normals.push_back(n / len);
    }
    out.points.emplace_back(p.x, p.y, p.z);
    if (colors) out.colors.push_back({p.r, p.g, p.b});
  }
  return out;
}

void OrientToward(PointSet& cloud, const Eigen::Vector3f& viewpoint) {
  for (std::size_t i = 0; i < cloud.normals.size(); ++i) {
    if (cloud.normals[i].dot(viewpoint - cloud.points[i]) < 0) cloud.normals[i] = -cloud.normals[i];
  }
}

}  // namespace

Status PreprocessOptions::Validate() const {
  if (!(min_depth >= 0) || !(max_depth > min_depth)) {
    return InvalidArgumentError("preprocess: need 0 <= min_depth < max_depth (m)");
  }
  if (!(voxel_size > 0)) return InvalidArgumentError("preprocess: voxel_size must be > 0 m");
  if (outlier_neighbours < 0 || (outlier_neighbours > 0 && !(outlier_stddev > 0))) {
    return InvalidArgumentError(
        "preprocess: outlier_neighbours must be >= 0 and outlier_stddev > 0");
  }
  if (normal_neighbours < 3)
    return InvalidArgumentError("preprocess: normal_neighbours must be >= 3");
  if (mls_radius < 0)
    return InvalidArgumentError("preprocess: mls_radius must be >= 0 m (0 = off)");
  if (icp_levels.empty())
    return InvalidArgumentError("preprocess: icp_levels needs at least one voxel size");
  for (double v : icp_levels) {
    if (!(v > 0)) return InvalidArgumentError("preprocess: every icp_levels voxel must be > 0 m");
  }
  if (threads < 1) return InvalidArgumentError("preprocess: threads must be >= 1");
  return Status::Ok();
}

PointSet VoxelDownsample(const PointSet& in, double voxel_size) {
  if (in.size() == 0) return in;
  auto cloud = ToPcl(in);
  pcl::VoxelGrid<PclPoint> grid;
  grid.setInputCloud(cloud);
  const float leaf = static_cast<float>(voxel_size);
  grid.setLeafSize(leaf, leaf, leaf);
  grid.setDownsampleAllData(true);
  PclCloud out;
  grid.filter(out);
  return FromPcl(out, in.has_normals(), in.has_colors());
}

PointSet RemoveStatisticalOutliers(const PointSet& in, int k, double stddev) {
  if (k <= 0 || in.size() <= static_cast<std::size_t>(k)) return in;
  auto cloud = ToPcl(in);
  pcl::StatisticalOutlierRemoval<PclPoint> sor;
  sor.setInputCloud(cloud);
  sor.setMeanK(k);
  sor.setStddevMulThresh(stddev);
  PclCloud out;
  sor.filter(out);
  return FromPcl(out, in.has_normals(), in.has_colors());
}

void EstimateNormals(PointSet& cloud, int k, const Eigen::Vector3f& viewpoint, int threads) {
  if (cloud.size() < 3) {
    cloud.normals.assign(cloud.size(), Eigen::Vector3f::UnitZ());
    return;
  }
  auto pc = ToPcl(cloud);
  pcl::NormalEstimationOMP<PclPoint, pcl::Normal> ne(static_cast<unsigned>(threads));
  ne.setInputCloud(pc);
  ne.setKSearch(std::min<int>(k, static_cast<int>(cloud.size())));
  ne.setViewPoint(viewpoint.x(), viewpoint.y(), viewpoint.z());
  pcl::PointCloud<pcl::Normal> normals;
  ne.compute(normals);
  PointSet out;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    Eigen::Vector3f n(normals[i].normal_x, normals[i].normal_y, normals[i].normal_z);
    if (!n.allFinite() || n.norm() < 1e-6f) continue;
    out.points.push_back(cloud.points[i]);
    out.normals.push_back(n.normalized());
    if (cloud.has_colors()) out.colors.push_back(cloud.colors[i]);
  }
  cloud = std::move(out);
}

PointSet SmoothMls(const PointSet& in, double radius, int threads) {
  if (radius <= 0 || in.size() < 10) return in;
  auto cloud = ToPcl(in);
  pcl::MovingLeastSquares<PclPoint, PclPoint> mls;
  mls.setInputCloud(cloud);
  mls.setSearchMethod(std::make_shared<pcl::search::KdTree<PclPoint>>());
  mls.setSearchRadius(radius);
  mls.setPolynomialOrder(2);
  mls.setComputeNormals(true);
  mls.setNumberOfThreads(static_cast<unsigned>(threads));
  PclCloud out;
  mls.process(out);
  // MLS output keeps the colour fields of the projected input points.
  return FromPcl(out, true, in.has_colors());
}

Result<ProcessedView> Preprocess(const View& view, const PreprocessOptions& options) {
  SOMKB_RETURN_IF_ERROR(options.Validate());
  ProcessedView out;
  out.info = view.info;
  const bool colors = view.colors.size() == view.points.size() && !view.colors.empty();
  PointSet raw;
  raw.points.reserve(view.points.size());
  const float zmin = static_cast<float>(options.min_depth);
  const float zmax = static_cast<float>(options.max_depth);
  auto in_range = [&](const Eigen::Vector3f& p) {
    return p.allFinite() && p.z() >= zmin && p.z() <= zmax;
  };
  if (view.organised()) {
    // Integral-image normals on the full-resolution grid, then averaged by the voxel grid.
    auto grid = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
    grid->width = static_cast<std::uint32_t>(view.width);
    grid->height = static_cast<std::uint32_t>(view.height);
    grid->is_dense = false;
    grid->resize(view.points.size());
    const float nan = std::numeric_limits<float>::quiet_NaN();
    for (std::size_t i = 0; i < view.points.size(); ++i) {
      const auto& p = view.points[i];
      if (in_range(p))
        (*grid)[i] = pcl::PointXYZ(p.x(), p.y(), p.z());
      else
        (*grid)[i] = pcl::PointXYZ(nan, nan, nan);
    }
    pcl::IntegralImageNormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
    ne.setNormalEstimationMethod(ne.AVERAGE_3D_GRADIENT);
    ne.setMaxDepthChangeFactor(0.02f);
    ne.setNormalSmoothingSize(10.0f);
    ne.setDepthDependentSmoothing(true);
    ne.setViewPoint(0.f, 0.f, 0.f);
    ne.setInputCloud(grid);
    pcl::PointCloud<pcl::Normal> normals;
    ne.compute(normals);
    raw.normals.reserve(view.points.size());
    if (colors) raw.colors.reserve(view.points.size());
    for (std::size_t i = 0; i < view.points.size(); ++i) {
      const auto& p = view.points[i];
      if (!in_range(p)) continue;
      ++out.raw_points;
      Eigen::Vector3f n(normals[i].normal_x, normals[i].normal_y, normals[i].normal_z);
      if (!n.allFinite() || n.norm() < 1e-6f) continue;
      raw.points.push_back(p);
      raw.normals.push_back(n.normalized());
      if (colors) raw.colors.push_back(view.colors[i]);
    }
  } else {
    for (std::size_t i = 0; i < view.points.size(); ++i) {
      if (!in_range(view.points[i])) continue;
      raw.points.push_back(view.points[i]);
      if (colors) raw.colors.push_back(view.colors[i]);
    }
    out.raw_points = raw.size();
  }
  if (out.raw_points == 0) {
    const std::string& name =
        view.info.depth_path.empty() ? view.info.rgb_path : view.info.depth_path;
    return FailedPreconditionError(
        name + ": no valid depth between " + std::to_string(options.min_depth) + " and " +
        std::to_string(options.max_depth) + " m; check the depth scale or the depth range options");
  }
  out.fine = VoxelDownsample(raw, options.voxel_size);
  raw = PointSet();
  out.fine =
      RemoveStatisticalOutliers(out.fine, options.outlier_neighbours, options.outlier_stddev);
  if (options.mls_radius > 0) {
    out.fine = SmoothMls(out.fine, options.mls_radius, options.threads);
    OrientToward(out.fine, Eigen::Vector3f::Zero());
  } else if (!out.fine.has_normals()) {
    EstimateNormals(out.fine, options.normal_neighbours, Eigen::Vector3f::Zero(), options.threads);
  }
  for (double v : options.icp_levels) {
    out.levels.push_back(v > options.voxel_size * 1.01 ? VoxelDownsample(out.fine, v) : out.fine);
    out.levels.back().colors.clear();
  }
  if (options.features && !view.gray.empty()) out.features = ExtractFeatures(view);
  return out;
}

}  // namespace somkb::mapping
