// SPDX-License-Identifier: BSD-3-Clause
//
// objects_figures: prints the figures of issue 16 items 7 and 2 over
// simulated kitchens: objects on counters and tables (recall by class,
// class accuracy, precision, position and height error against truth.json)
// and the plane segmentation time per 640x480 view on one core -- ours, the
// reference (pre-optimisation) implementation and PCL's integral-image
// normals + OrganizedMultiPlaneSegmentation, on the same views in the same
// run. Figures are printed, never asserted.
// Usage: objects_figures [--seeds N] [--frames F] [--work DIR] [--path sweep|handheld|both]
//                        [--import] [--smoke]
//   Each seed is simulated into WORK/<path>_<seed> (reused when present) and
//   interpreted at the true poses (--import: at the registered ones, scored
//   through the trajectory alignment).

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "figures_util.h"
#include "mapping/planes_reference.h"
#include "somkb/mapping/capture.h"
#include "somkb/mapping/evaluate.h"
#include "somkb/mapping/evaluate_objects.h"
#include "somkb/mapping/import.h"
#include "somkb/mapping/interpret.h"
#include "somkb/sim/simulator.h"

namespace fs = std::filesystem;
using namespace somkb::mapping;  // NOLINT: a driver program
using somkb::mapping::figures::CpuSeconds;
using somkb::mapping::figures::Pct;
namespace sim = somkb::sim;

namespace {

double Median(std::vector<double> v) { return MedianOf(std::move(v)); }

}  // namespace

int main(int argc, char** argv) {
  figures::SweepArgs args;
  args.work = "/tmp/objects_figures";
  bool use_import = false;
  const bool parsed =
      figures::ParseSweepArgs(argc, argv, "objects_figures", args, [&](const std::string& f) {
        if (f != "--import") return false;
        use_import = true;
        return true;
      });
  if (!parsed) return 2;
  const int seeds = args.seeds, frames = args.frames;
  const std::string& work = args.work;
  const std::vector<sim::CameraPathKind>& paths = args.paths;
  ObjectScore all;
  std::vector<double> ours_ms, ref_ms, pcl_ms;
  std::size_t ours_planes = 0, ref_planes = 0, pcl_planes = 0, same_label = 0, labels = 0;
  int plane_count_equal = 0, timed_views = 0;
  for (sim::CameraPathKind path : paths) {
    for (int seed = 1; seed <= seeds; ++seed) {
      const std::string dir = work + "/" + figures::PathName(path) + "_" + std::to_string(seed) +
                              "_f" + std::to_string(frames);
      auto capture = figures::SeedCapture(dir, seed, frames, path);
      if (!capture.ok()) {
        std::printf("%s: %s\n", dir.c_str(), capture.status().ToString().c_str());
        return 1;
      }
      std::vector<Eigen::Isometry3d> poses, truth;
      for (const auto& f : capture->frames()) truth.push_back(*f.truth);
      poses = truth;
      if (use_import) {
        ImportOptions io = figures::ImportOptionsFor(path);
        io.interpret = false;
        auto imp = ImportCapture(dir, io);
        if (!imp.ok()) {
          std::printf("%s: import failed: %s\n", dir.c_str(), imp.status().ToString().c_str());
          continue;
        }
        poses = imp->poses;
      }
      auto map = InterpretCapture(*capture, poses);
      if (!map.ok()) {
        std::printf("%s: interpret failed: %s\n", dir.c_str(), map.status().ToString().c_str());
        continue;
      }
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      if (use_import) {
        auto a = AlignTrajectory(poses, truth);
        if (!a.ok()) {
          std::printf("%s: %s\n", dir.c_str(), a.status().ToString().c_str());
          continue;
        }
        T = *a;
      }
      auto score = EvaluateObjects(*map, dir + "/truth.json", T);
      if (!score.ok()) {
        std::printf("%s: %s\n", dir.c_str(), score.status().ToString().c_str());
        return 1;
      }
      all.truth += score->truth;
      all.built += score->built;
      all.matched += score->matched;
      all.right += score->right;
      for (const auto& [k, c] : score->classes) {
        auto& a = all.classes[k];
        a.truth += c.truth;
        a.found += c.found;
        a.right += c.right;
        a.built += c.built;
      }
      all.position_errors.insert(all.position_errors.end(), score->position_errors.begin(),
                                 score->position_errors.end());
      all.height_errors.insert(all.height_errors.end(), score->height_errors.begin(),
                               score->height_errors.end());
      std::printf(
          "%s: objects truth %d built %d matched %d right class %d; position error median "
          "%.1f mm\n",
          dir.c_str(), score->truth, score->built, score->matched, score->right,
          1000 * MedianOf(score->position_errors));
      // Plane segmentation on a few of the same views: ours, the reference, PCL.
      for (std::size_t i = 0; i < capture->size();
           i += std::max<std::size_t>(1, capture->size() / 6)) {
        auto v = capture->LoadView(i);
        if (!v.ok()) continue;
        double t0 = CpuSeconds();
        auto ours = SegmentPlanes(*v);
        ours_ms.push_back(1000 * (CpuSeconds() - t0));
        t0 = CpuSeconds();
        auto ref = somkb::mapping::test_support::SegmentPlanesReference(*v);
        ref_ms.push_back(1000 * (CpuSeconds() - t0));
        std::size_t np = 0;
        pcl_ms.push_back(1000 * figures::PclOmpsSeconds(*v, &np));
        if (!ours.ok() || !ref.ok()) continue;
        ++timed_views;
        ours_planes += ours->planes.size();
        ref_planes += ref->planes.size();
        pcl_planes += np;
        plane_count_equal += ours->planes.size() == ref->planes.size();
        for (std::size_t p = 0; p < ours->labels.size(); ++p)
          same_label += ours->labels[p] == ref->labels[p];
        labels += ours->labels.size();
      }
      std::fflush(stdout);
    }
  }
  std::printf(
      "ALL objects on supports: recall %.1f%% (%d/%d), right class %.1f%% of matched "
      "(%d/%d), precision %.1f%% (%d built); position error median %.1f mm max %.1f mm; "
      "height error median %.1f mm\n",
      Pct(all.matched, all.truth), all.matched, all.truth, Pct(all.right, all.matched), all.right,
      all.matched, Pct(all.matched, all.built), all.built, 1000 * MedianOf(all.position_errors),
      1000 * MaxOf(all.position_errors), 1000 * MedianOf(all.height_errors));
  for (const auto& [k, c] : all.classes)
    std::printf("  %-16s truth %3d found %3d (%.1f%%) right class %3d (%.1f%%) built %3d\n",
                k.c_str(), c.truth, c.found, Pct(c.found, c.truth), c.right, Pct(c.right, c.truth),
                c.built);
  std::printf(
      "plane segmentation per 640x480 view, CPU ms on one core, median over %d views: ours %.2f, "
      "reference (before) %.2f (ratio %.2f), PCL IntegralImageNormalEstimation + "
      "OrganizedMultiPlaneSegmentation %.2f (ratio PCL/ours %.1f); planes per view ours %.1f "
      "reference %.1f PCL %.1f; plane count equal to the reference in %d/%d views, labels equal "
      "%.4f%%\n",
      timed_views, Median(ours_ms), Median(ref_ms),
      Median(ref_ms) / std::max(1e-9, Median(ours_ms)), Median(pcl_ms),
      Median(pcl_ms) / std::max(1e-9, Median(ours_ms)),
      static_cast<double>(ours_planes) / std::max(1, timed_views),
      static_cast<double>(ref_planes) / std::max(1, timed_views),
      static_cast<double>(pcl_planes) / std::max(1, timed_views), plane_count_equal, timed_views,
      labels ? 100.0 * same_label / labels : 0.0);
  return 0;
}
