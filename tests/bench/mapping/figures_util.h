// SPDX-License-Identifier: BSD-3-Clause
//
// What the interpretation figure drivers (interpret_figures, objects_figures)
// share: the seed sweep's simulated captures, the camera paths, and PCL's
// organised plane segmentation timed as the peer on one core.
#pragma once

#include <pcl/features/integral_image_normal.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/segmentation/organized_multi_plane_segmentation.h>
#include <time.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "somkb/mapping/capture.h"
#include "somkb/mapping/import.h"
#include "somkb/sim/simulator.h"

namespace somkb::mapping::figures {

// Thread CPU time: the figures are per core, and the machine may be shared.
inline double CpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return t.tv_sec + 1e-9 * t.tv_nsec;
}

inline double Pct(int a, int b) { return b > 0 ? 100.0 * a / b : 0.0; }

// PCL's organised pipeline on one view (integral-image normals +
// OrganizedMultiPlaneSegmentation): CPU seconds; its plane count in *planes.
inline double PclOmpsSeconds(const View& v, std::size_t* planes) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  cloud->width = v.width;
  cloud->height = v.height;
  cloud->is_dense = false;
  cloud->points.resize(v.points.size());
  for (std::size_t i = 0; i < v.points.size(); ++i) {
    cloud->points[i].x = v.points[i].x();
    cloud->points[i].y = v.points[i].y();
    cloud->points[i].z = v.points[i].z();
  }
  const double t0 = CpuSeconds();
  pcl::PointCloud<pcl::Normal>::Ptr normals(new pcl::PointCloud<pcl::Normal>);
  pcl::IntegralImageNormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
  ne.setNormalEstimationMethod(ne.COVARIANCE_MATRIX);
  ne.setMaxDepthChangeFactor(0.02f);
  ne.setNormalSmoothingSize(10.0f);
  ne.setInputCloud(cloud);
  ne.compute(*normals);
  pcl::OrganizedMultiPlaneSegmentation<pcl::PointXYZ, pcl::Normal, pcl::Label> mps;
  mps.setMinInliers(600);
  mps.setAngularThreshold(12.0 * M_PI / 180.0);
  mps.setDistanceThreshold(0.02);
  mps.setInputNormals(normals);
  mps.setInputCloud(cloud);
  std::vector<pcl::PlanarRegion<pcl::PointXYZ>,
              Eigen::aligned_allocator<pcl::PlanarRegion<pcl::PointXYZ>>>
      regions;
  mps.segment(regions);
  *planes = regions.size();
  return CpuSeconds() - t0;
}

// The camera paths of --path sweep|handheld|both (empty for anything else).
inline std::vector<sim::CameraPathKind> PathsOf(const std::string& arg) {
  std::vector<sim::CameraPathKind> paths;
  if (arg == "sweep" || arg == "both") paths.push_back(sim::CameraPathKind::kSweep);
  if (arg == "handheld" || arg == "both") paths.push_back(sim::CameraPathKind::kHandheld);
  return paths;
}

inline const char* PathName(sim::CameraPathKind path) {
  return path == sim::CameraPathKind::kSweep ? "sweep" : "handheld";
}

// The options both drivers take: --seeds N --frames F --work DIR
// --path sweep|handheld|both --smoke (1 seed, 6 frames, sweep).
struct SweepArgs {
  int seeds = 5, frames = 60;
  std::string work;
  std::vector<sim::CameraPathKind> paths;
};

// Parses argv into `a` (work: its default); a flag of the driver's own goes
// to `flag`, which says whether it knew it. False after printing why, for
// exit status 2.
inline bool ParseSweepArgs(int argc,
                           char** argv,
                           const char* driver,
                           SweepArgs& a,
                           const std::function<bool(const std::string&)>& flag) {
  std::string path_arg = "both";
  bool smoke = false;
  for (int i = 1; i < argc; ++i) {
    const std::string f = argv[i];
    const bool valued = f == "--seeds" || f == "--frames" || f == "--work" || f == "--path";
    if (valued && i + 1 >= argc) {
      std::fprintf(stderr, "%s: %s needs a value\n", driver, f.c_str());
      return false;
    }
    try {
      if (f == "--seeds")
        a.seeds = std::stoi(argv[++i]);
      else if (f == "--frames")
        a.frames = std::stoi(argv[++i]);
      else if (f == "--work")
        a.work = argv[++i];
      else if (f == "--path")
        path_arg = argv[++i];
      else if (f == "--smoke")
        smoke = true;
      else if (!flag(f)) {
        std::fprintf(stderr, "%s: unknown option %s (see the file's header)\n", driver, f.c_str());
        return false;
      }
    } catch (const std::exception&) {
      std::fprintf(stderr, "%s: %s needs a whole number (got '%s')\n", driver, f.c_str(), argv[i]);
      return false;
    }
  }
  if (smoke) {
    a.seeds = 1;
    a.frames = 6;
    path_arg = "sweep";
  }
  a.paths = PathsOf(path_arg);
  if (a.paths.empty()) {
    std::fprintf(stderr, "%s: --path must be sweep, handheld or both\n", driver);
    return false;
  }
  return true;
}

// The capture of one seed of the sweep in `dir`: simulated there first
// unless its truth.json is already present (reruns reuse it).
inline Result<Capture> SeedCapture(const std::string& dir,
                                   int seed,
                                   int frames,
                                   sim::CameraPathKind path) {
  if (!std::filesystem::exists(dir + "/truth.json")) {
    sim::SimulatorOptions so;
    so.kitchen.seed = seed;
    so.frames = frames;
    so.path = path;
    so.out = dir;
    so.overwrite = true;
    so.interactions = 0;
    auto made = sim::SimulateCapture(so);
    if (!made.ok()) return made.status().WithContext("simulating " + dir);
  }
  return Capture::Open(dir);
}

// The import's options for a path: a handheld camera has no odometry prior
// on height and tilt.
inline ImportOptions ImportOptionsFor(sim::CameraPathKind path) {
  ImportOptions io;
  if (path == sim::CameraPathKind::kHandheld) io.odom_vertical_sigma = io.odom_tilt_sigma_deg = 0;
  return io;
}

}  // namespace somkb::mapping::figures
