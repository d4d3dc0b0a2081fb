// SPDX-License-Identifier: BSD-3-Clause
//
// interpret_figures: prints the interpretation figures of issue 16 over
// simulated kitchens: front recall/precision and width/height error, handle
// recall/precision (specular ones separately) and position error, class
// accuracy, the per-view plane segmentation time beside PCL's
// OrganizedMultiPlaneSegmentation on the same views, and the interpretation
// time. Figures are printed, never asserted.
// Usage: interpret_figures [--seeds N] [--frames F] [--work DIR] [--path sweep|handheld|both]
//                          [--truth-poses] [--fresh-import] [--no-align] [--verbose]
//                          [--smoke]
//   Each seed is simulated into WORK/<path>_<seed>, imported (registration),
//   interpreted at the import's poses (--truth-poses: at the true ones) and
//   scored against its truth.json through the trajectory alignment. The import's
//   poses are cached in WORK/<path>_<seed>/import_poses.txt (--fresh-import ignores it).
//   --no-align: fronts voted at the poses as they are (no per-view shift on fronts).
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "figures_util.h"
#include "somkb/mapping/capture.h"
#include "somkb/mapping/evaluate.h"
#include "somkb/mapping/import.h"
#include "somkb/mapping/interpret.h"
#include "somkb/sim/simulator.h"

namespace fs = std::filesystem;
using namespace somkb::mapping;  // NOLINT: a driver program
using somkb::mapping::figures::Pct;
namespace sim = somkb::sim;
using Clock = std::chrono::steady_clock;

namespace {

double Since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

// The import's poses are cached beside the capture (WORK/<path>_<seed>/import_poses.txt,
// one 3x4 world_from_camera per line) so that reruns of the interpretation skip the
// registration; delete the file (or pass --fresh-import) to register again.
bool ReadPoses(const std::string& file, std::size_t n, std::vector<Eigen::Isometry3d>& poses) {
  std::ifstream in(file);
  if (!in) return false;
  poses.clear();
  for (std::size_t i = 0; i < n; ++i) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c)
        if (!(in >> T.matrix()(r, c))) return false;
    poses.push_back(T);
  }
  return true;
}

void WritePoses(const std::string& file, const std::vector<Eigen::Isometry3d>& poses) {
  std::ofstream out(file);
  out.precision(17);
  for (const auto& T : poses) {
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) out << T.matrix()(r, c) << (r == 2 && c == 3 ? '\n' : ' ');
  }
}

struct Totals {
  InterpretScore sum;
  std::vector<double> size_err, pos_err, handle_err, cab_size_err[3], cab_pos_err;
  double seg_ms = 0, pcl_ms = 0, interp_s = 0, planes_s = 0, fronts_s = 0, objects_s = 0;
  int seg_views = 0, pcl_views = 0;
  std::size_t ours_planes = 0, pcl_planes = 0;
};

void Add(Totals& t, const InterpretScore& s) {
  auto& a = t.sum;
  a.truth_fronts += s.truth_fronts;
  a.built_fronts += s.built_fronts;
  a.matched_fronts += s.matched_fronts;
  a.truth_handles += s.truth_handles;
  a.built_handles += s.built_handles;
  a.matched_handles += s.matched_handles;
  a.truth_specular += s.truth_specular;
  a.matched_specular += s.matched_specular;
  a.built_specular += s.built_specular;
  a.false_specular += s.false_specular;
  a.class_right += s.class_right;
  a.cabinets += s.cabinets;
  a.truth_cabinets += s.truth_cabinets;
  a.matched_cabinets += s.matched_cabinets;
  for (int i = 0; i < 3; ++i)
    t.cab_size_err[i].insert(t.cab_size_err[i].end(), s.cabinet_size_errors[i].begin(),
                             s.cabinet_size_errors[i].end());
  t.cab_pos_err.insert(t.cab_pos_err.end(), s.cabinet_position_errors.begin(),
                       s.cabinet_position_errors.end());
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) a.confusion[i][j] += s.confusion[i][j];
  t.size_err.insert(t.size_err.end(), s.front_size_errors.begin(), s.front_size_errors.end());
  t.pos_err.insert(t.pos_err.end(), s.front_position_errors.begin(), s.front_position_errors.end());
  t.handle_err.insert(t.handle_err.end(), s.handle_position_errors.begin(),
                      s.handle_position_errors.end());
}

void PrintScore(const char* name,
                const InterpretScore& s,
                const std::vector<double>& size_err,
                const std::vector<double>& handle_err) {
  std::printf(
      "%s: fronts recall %.1f%% (%d/%d) precision %.1f%% (%d built); w/h error median %.1f mm max "
      "%.1f mm | handles recall %.1f%% (%d/%d) precision %.1f%% (%d built), specular recall "
      "%.1f%% (%d/%d) false specular %d; position error median %.1f mm max %.1f mm | classes "
      "right %.1f%% (%d/%d) | cabinets %d\n",
      name, Pct(s.matched_fronts, s.truth_fronts), s.matched_fronts, s.truth_fronts,
      Pct(s.matched_fronts, s.built_fronts), s.built_fronts, 1000 * MedianOf(size_err),
      1000 * MaxOf(size_err), Pct(s.matched_handles, s.truth_handles), s.matched_handles,
      s.truth_handles, Pct(s.matched_handles, s.built_handles), s.built_handles,
      Pct(s.matched_specular, s.truth_specular), s.matched_specular, s.truth_specular,
      s.false_specular, 1000 * MedianOf(handle_err), 1000 * MaxOf(handle_err),
      Pct(s.class_right, s.matched_fronts), s.class_right, s.matched_fronts, s.cabinets);
}

}  // namespace

int main(int argc, char** argv) {
  figures::SweepArgs args;
  args.work = "/tmp/interpret_figures";
  bool truth_poses = false, verbose = false, fresh_import = false, align = true;
  const bool parsed =
      figures::ParseSweepArgs(argc, argv, "interpret_figures", args, [&](const std::string& f) {
        if (f == "--truth-poses")
          truth_poses = true;
        else if (f == "--verbose")
          verbose = true;
        else if (f == "--fresh-import")
          fresh_import = true;
        else if (f == "--no-align")
          align = false;
        else
          return false;
        return true;
      });
  if (!parsed) return 2;
  const int seeds = args.seeds, frames = args.frames;
  const std::string& work = args.work;
  const std::vector<sim::CameraPathKind>& paths = args.paths;
  Totals all;
  for (sim::CameraPathKind path : paths) {
    for (int seed = 1; seed <= seeds; ++seed) {
      const std::string dir = work + "/" + figures::PathName(path) + "_" + std::to_string(seed);
      auto capture = figures::SeedCapture(dir, seed, frames, path);
      if (!capture.ok()) {
        std::printf("%s: %s\n", dir.c_str(), capture.status().ToString().c_str());
        return 1;
      }
      std::vector<Eigen::Isometry3d> poses, truth;
      for (const auto& f : capture->frames()) truth.push_back(*f.truth);
      double import_s = 0;
      const std::string pose_cache = dir + "/import_poses.txt";
      if (truth_poses) {
        poses = truth;
      } else if (!fresh_import && ReadPoses(pose_cache, truth.size(), poses)) {
        std::printf("%s: import's poses from %s\n", dir.c_str(), pose_cache.c_str());
      } else {
        const ImportOptions io = figures::ImportOptionsFor(path);
        const auto t0 = Clock::now();
        auto imp = ImportCapture(dir, io);
        import_s = Since(t0);
        if (!imp.ok()) {
          std::printf("%s: import failed: %s\n", dir.c_str(), imp.status().ToString().c_str());
          continue;
        }
        poses = imp->poses;
        if (poses.size() == truth.size()) WritePoses(pose_cache, poses);
      }
      const auto t0 = Clock::now();
      InterpretOptions iopt;
      iopt.align_views_on_fronts = align;
      // Stage times from the progress reports: each stage starts with its first.
      std::vector<std::pair<std::string, Clock::time_point>> starts;
      iopt.progress = [&](const std::string& stage, std::size_t, std::size_t) {
        if (starts.empty() || starts.back().first != stage)
          starts.emplace_back(stage, Clock::now());
      };
      auto map = InterpretCapture(*capture, poses, iopt);
      const double interp_s = Since(t0);
      const auto t_end = Clock::now();
      double planes_s = interp_s, fronts_s = 0, objects_s = 0;
      for (std::size_t k = 0; k < starts.size(); ++k) {
        const auto until = k + 1 < starts.size() ? starts[k + 1].second : t_end;
        const double sec = std::chrono::duration<double>(until - starts[k].second).count();
        if (starts[k].first == "fronts") fronts_s = sec;
        if (starts[k].first == "objects") objects_s = sec;
      }
      planes_s = interp_s - fronts_s - objects_s;
      if (!map.ok()) {
        std::printf("%s: interpret failed: %s\n", dir.c_str(), map.status().ToString().c_str());
        continue;
      }
      auto T = AlignTrajectory(poses, truth);
      if (verbose) {
        // How far the aligned import poses are from the truth: what blurs the fronts.
        std::vector<double> dt, dr;
        for (std::size_t i = 0; i < poses.size(); ++i) {
          const Eigen::Isometry3d e = truth[i].inverse() * (*T * poses[i]);
          dt.push_back(e.translation().norm());
          dr.push_back(Eigen::AngleAxisd(e.linear()).angle() * 180.0 / M_PI);
        }
        std::printf(
            "  poses vs truth: position median %.1f mm max %.1f mm, rotation median %.2f deg "
            "max %.2f deg\n",
            1000 * MedianOf(dt), 1000 * MaxOf(dt), MedianOf(dr), MaxOf(dr));
        for (const MapPlane& m : map->planes) {
          const Eigen::Vector3d c = *T * m.moments.Mean();
          std::printf("  plane %-7s n=(%.2f %.2f %.2f) c=(%.2f %.2f %.2f) %.2fx%.2f area %.2f\n",
                      PlaneClassName(m.klass), m.fit.normal.x(), m.fit.normal.y(), m.fit.normal.z(),
                      c.x(), c.y(), c.z(), m.max.x() - m.min.x(), m.max.y() - m.min.y(), m.area);
        }
        // Each front plane as the views misplace it: the in-plane (x, y) and
        // normal displacement by each view's pose error where the view looks
        // at it (6 mm gaps between fronts blur when views disagree by more).
        for (const MapPlane& m : map->planes) {
          if (m.klass != PlaneClass::kFront || m.area < 0.3) continue;
          const Eigen::Isometry3d P = *T * m.T_world_plane;
          std::vector<double> ex, ey, ez;
          for (int v : m.views) {
            const Eigen::Isometry3d E = *T * poses[v] * truth[v].inverse();
            // Where the view looks at the plane: its optical axis's hit, kept in the extent.
            const Eigen::Isometry3d Cp = P.inverse() * truth[v];
            const Eigen::Vector3d o = Cp.translation(), axis = Cp.linear().col(2);
            Eigen::Vector3d at = o - (o.z() / std::min(-1e-3, axis.z())) * axis;
            at.x() = std::clamp(at.x(), m.min.x(), m.max.x());
            at.y() = std::clamp(at.y(), m.min.y(), m.max.y());
            at.z() = 0;
            const Eigen::Vector3d pw = P * at;
            const Eigen::Vector3d dl = P.linear().transpose() * (E * pw - pw);
            ex.push_back(std::abs(dl.x()));
            ey.push_back(std::abs(dl.y()));
            ez.push_back(std::abs(dl.z()));
          }
          const Eigen::Vector3d c = P.translation();
          std::printf(
              "  front plane c=(%.2f %.2f %.2f) %zu views: |dx| median %.1f max %.1f mm, |dy| %.1f "
              "/ %.1f mm, |dz| %.1f / %.1f mm\n",
              c.x(), c.y(), c.z(), m.views.size(), 1000 * MedianOf(ex), 1000 * MaxOf(ex),
              1000 * MedianOf(ey), 1000 * MaxOf(ey), 1000 * MedianOf(ez), 1000 * MaxOf(ez));
        }
        for (const Front& f : map->fronts) {
          const Eigen::Vector3d c = *T * f.T_world_front.translation();
          std::printf("  front %s c=(%.3f %.3f %.3f) %.3fx%.3f handles %zu\n",
                      FrontClassName(f.klass), c.x(), c.y(), c.z(), f.width, f.height,
                      f.handles.size());
        }
        for (const Handle3d& h : map->handles) {
          const Eigen::Vector3d c = *T * h.position;
          std::printf("  handle%s c=(%.3f %.3f %.3f) size %.3f %.3f %.3f\n",
                      h.specular ? " specular" : "", c.x(), c.y(), c.z(), h.size.x(), h.size.y(),
                      h.size.z());
        }
      }
      auto score = EvaluateInterpretation(*map, dir + "/truth.json", *T);
      if (!score.ok()) {
        std::printf("%s: %s\n", dir.c_str(), score.status().ToString().c_str());
        return 1;
      }
      Add(all, *score);
      all.interp_s += interp_s;
      all.planes_s += planes_s;
      all.fronts_s += fronts_s;
      all.objects_s += objects_s;
      all.seg_ms += 1000 * map->segment_seconds;
      all.seg_views += static_cast<int>(map->views);
      // PCL's OMPS on a few of the same views.
      for (std::size_t i = 0; i < capture->size();
           i += std::max<std::size_t>(1, capture->size() / 6)) {
        auto v = capture->LoadView(i);
        if (!v.ok()) continue;
        std::size_t np = 0;
        all.pcl_ms += 1000 * figures::PclOmpsSeconds(*v, &np);
        all.pcl_planes += np;
        auto seg = SegmentPlanes(*v);
        if (seg.ok()) all.ours_planes += seg->planes.size();
        ++all.pcl_views;
      }
      const std::string name = dir + (truth_poses ? " (true poses)" : "");
      PrintScore(name.c_str(), *score, score->front_size_errors, score->handle_position_errors);
      std::printf(
          "%s: %zu views, import %.1f s, interpretation %.2f s (planes %.2f s, fronts %.2f s, "
          "objects %.2f s; segmentation %.1f ms/view)\n",
          dir.c_str(), map->views, import_s, interp_s, planes_s, fronts_s, objects_s,
          1000 * map->segment_seconds / std::max<std::size_t>(1, map->views));
      std::fflush(stdout);
    }
  }
  PrintScore("ALL", all.sum, all.size_err, all.handle_err);
  std::printf(
      "goals (issue 16): handles recall >= 99.5%% (specular included), precision 100%%, median "
      "position error <= 5 mm (SOM+: 95%%); fronts recall and precision >= 99%%, w/h error median "
      "<= 5 mm, max <= 10 mm; classes >= 98%% right; segmentation <= 5 ms per view; "
      "interpretation <= 10 s per 60-view capture, peak memory <= 1.5 GB\n");
  std::printf("front position error median %.1f mm max %.1f mm\n", 1000 * MedianOf(all.pos_err),
              1000 * MaxOf(all.pos_err));
  std::printf(
      "cabinets: %d/%d truth bodies matched (%d built); width/height/depth error median %.1f / "
      "%.1f / %.1f mm; position error median %.1f mm\n",
      all.sum.matched_cabinets, all.sum.truth_cabinets, all.sum.cabinets,
      1000 * MedianOf(all.cab_size_err[0]), 1000 * MedianOf(all.cab_size_err[1]),
      1000 * MedianOf(all.cab_size_err[2]), 1000 * MedianOf(all.cab_pos_err));
  std::printf("confusion [truth Drawer/Door/Appliance][built Drawer/Door/Appliance]:");
  for (int i = 0; i < 3; ++i)
    std::printf(" [%d %d %d]", all.sum.confusion[i][0], all.sum.confusion[i][1],
                all.sum.confusion[i][2]);
  std::printf("\n");
  std::printf(
      "plane segmentation per 640x480 view (one core): ours %.2f ms (over %d views); PCL "
      "IntegralImageNormalEstimation + OrganizedMultiPlaneSegmentation %.2f ms (over %d of the "
      "same views; planes per view ours %.1f, PCL %.1f)\n",
      all.seg_ms / std::max(1, all.seg_views), all.seg_views,
      all.pcl_ms / std::max(1, all.pcl_views), all.pcl_views,
      static_cast<double>(all.ours_planes) / std::max(1, all.pcl_views),
      static_cast<double>(all.pcl_planes) / std::max(1, all.pcl_views));
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  std::printf(
      "interpretation wall time %.2f s per capture (2 threads: planes %.2f s, fronts %.2f s, "
      "objects %.2f s); peak RSS %.0f MB (whole run)\n",
      all.interp_s / std::max<std::size_t>(1, paths.size() * seeds),
      all.planes_s / std::max<std::size_t>(1, paths.size() * seeds),
      all.fronts_s / std::max<std::size_t>(1, paths.size() * seeds),
      all.objects_s / std::max<std::size_t>(1, paths.size() * seeds), ru.ru_maxrss / 1024.0);
  return 0;
}
