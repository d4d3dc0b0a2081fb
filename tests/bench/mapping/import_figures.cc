// SPDX-License-Identifier: BSD-3-Clause
//
// import_figures: prints the registration/import figures of issue 7.
//   ATE (TUM definition) of the import on ../shared/data/tum_fr1_desk and on a
//   simulated kitchen (--sim DIR), beside the raw odometry's ATE; ICP time and
//   accuracy per pair against PCL's point-to-point IterativeClosestPoint in the
//   same run; the pairwise chain's per-pair inlier RMSE; wall time and peak
//   memory of a whole import. Figures are printed, never asserted.
// Usage: import_figures [--shared DIR] [--sim CAPTURE] [--make-sim DIR] [--repeat N] [--smoke]
// [--sim-only]
//   --variants CAPTURE [--verbose] preprocesses CAPTURE once and prints the ATE of registration
//   variants.
//   --seed-sweep WORKDIR [--seeds LIST] [--frames N] renders simulator captures (cached in
//   WORKDIR) over seeds and both paths and prints median/worst ATE with the pose guess and as
//   wide baselines (every 4th view, no pose guess), then tum_fr1_desk and mrpt_pbmap (issue 15);
//   --no-before leaves out the registration of before (the legacy peer), halving its time.
//   --make-sim DIR renders a 60-frame kitchen sweep there first (the simulator's
//   defaults: 5 cm / 5 deg odometry drift) unless DIR already holds a capture.
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/registration/icp.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "ref_poses.h"
#include "somkb/mapping/capture.h"
#include "somkb/mapping/import.h"
#include "somkb/mapping/preprocess.h"
#include "somkb/mapping/registration.h"
#include "somkb/sim/simulator.h"

namespace fs = std::filesystem;
using namespace somkb::mapping;  // NOLINT: a driver program
using namespace somkb::sim;      // NOLINT: its --make-sim capture
using somkb::Result;
using somkb::Status;
using Clock = std::chrono::steady_clock;

namespace {

double Since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

// The machine's load (other processes share the cores): figures are read with it.
std::string LoadAverage() {
  std::FILE* f = std::fopen("/proc/loadavg", "r");
  if (!f) return "n/a";
  char buf[128] = {0};
  const bool ok = std::fgets(buf, sizeof buf, f) != nullptr;
  std::fclose(f);
  std::string s = ok ? buf : "n/a";
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s;
}

double PeakRssMb() {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  return static_cast<double>(ru.ru_maxrss) / 1024.0;
}

void PoseError(const Eigen::Isometry3d& est,
               const Eigen::Isometry3d& truth,
               double& mm,
               double& deg) {
  const Eigen::Isometry3d d = truth.inverse() * est;
  mm = d.translation().norm() * 1000.0;
  deg = Eigen::AngleAxisd(d.linear()).angle() * 180.0 / M_PI;
}

void ImportFigure(const char* name, const std::string& dir, ImportOptions opt) {
  // When each stage finished (elapsed since the start), to see where the time goes.
  std::vector<std::pair<std::string, double>> stages;
  opt.progress = [&](const ImportProgress& p) {
    if (p.done != p.total) return;
    if (!stages.empty() && stages.back().first == p.stage)
      stages.back().second = p.elapsed_s;
    else
      stages.emplace_back(p.stage, p.elapsed_s);
  };
  const auto t0 = Clock::now();
  auto r = ImportCapture(dir, opt);
  const double wall = Since(t0);
  if (!r.ok()) {
    std::printf("%s: import failed: %s\n", name, r.status().ToString().c_str());
    return;
  }
  std::size_t accepted_loops = 0, loops = 0;
  for (const auto& p : r->pairs) {
    if (p.loop) {
      ++loops;
      accepted_loops += p.accepted;
    }
  }
  std::printf(
      "%s: %zu views, import %.2f s wall, peak RSS %.0f MB, %zu raw -> %zu merged points, "
      "%zu/%zu loop pairs kept, %d pruned\n",
      name, r->poses.size(), wall, PeakRssMb(), r->raw_points, r->merged_points, accepted_loops,
      loops, r->pose_graph.pruned_edges);
  std::printf("%s: stage wall times:", name);
  double before = 0;
  for (const auto& [stage, at] : stages) {
    std::printf(" %s %.1f s", stage.c_str(), at - before);
    before = at;
  }
  std::printf("\n");
  if (r->ate_rmse >= 0) {
    std::printf("%s: ATE RMSE %.1f mm (import)   pose guess ATE %s\n", name, r->ate_rmse * 1000,
                r->guess_ate_rmse >= 0
                    ? (std::to_string(r->guess_ate_rmse * 1000).substr(0, 6) + " mm").c_str()
                    : "n/a (no odometry: identity)");
    if (r->guess_ate_rmse < 0) {
      std::vector<Eigen::Isometry3d> ident(r->poses.size(), Eigen::Isometry3d::Identity()), truth;
      for (const auto& f : r->frames) truth.push_back(*f.truth);
      // Identity poses have no extent to align: ATE of "no motion" is the truth's spread about its
      // mean.
      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      for (const auto& t : truth) mean += t.translation();
      mean /= static_cast<double>(truth.size());
      double s = 0;
      for (const auto& t : truth) s += (t.translation() - mean).squaredNorm();
      std::printf("%s: raw identity (no motion) ATE %.1f mm\n", name,
                  std::sqrt(s / static_cast<double>(truth.size())) * 1000);
    }
  }
}

pcl::PointCloud<pcl::PointXYZ>::Ptr ToPcl(const PointSet& s) {
  auto c = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  for (const auto& p : s.points) c->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
  return c;
}

// Our ICP against PCL's point-to-point ICP on one pair (both from `init`).
void IcpVersusPcl(const char* name,
                  const ProcessedView& src,
                  const ProcessedView& tgt,
                  const std::vector<double>& levels,
                  const Eigen::Isometry3d& init,
                  const Eigen::Isometry3d* truth,
                  int repeat,
                  double pcl_max_corr) {
  std::vector<double> ours_t, pcl_t;
  PairResult ours;
  Eigen::Isometry3d theirs = Eigen::Isometry3d::Identity();
  int pcl_iters = 0;
  for (int k = 0; k < repeat; ++k) {
    auto t0 = Clock::now();
    auto r = RegisterPointToPlane(src.levels, tgt.levels, levels, init, {});
    ours_t.push_back(Since(t0));
    if (!r.ok()) {
      std::printf("%s: our ICP failed: %s\n", name, r.status().ToString().c_str());
      return;
    }
    ours = *r;
  }
  auto s = ToPcl(src.levels.back());
  auto t = ToPcl(tgt.levels.back());
  for (int k = 0; k < repeat; ++k) {
    pcl::IterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> icp;
    icp.setInputSource(s);
    icp.setInputTarget(t);
    icp.setMaxCorrespondenceDistance(pcl_max_corr);
    icp.setMaximumIterations(100);
    icp.setTransformationEpsilon(1e-10);
    icp.setEuclideanFitnessEpsilon(1e-12);
    pcl::PointCloud<pcl::PointXYZ> out;
    auto t0 = Clock::now();
    icp.align(out, init.matrix().cast<float>());
    pcl_t.push_back(Since(t0));
    theirs.matrix() = icp.getFinalTransformation().cast<double>();
    pcl_iters = 0;
  }
  (void)pcl_iters;
  const double mo = Median(ours_t), mp = Median(pcl_t);
  std::printf(
      "%s: ICP per pair median of %d: ours (point-to-plane LM, %zu levels, %zu pts) %.3f s, "
      "PCL IterativeClosestPoint (%zu pts) %.3f s, PCL/ours %.1fx\n",
      name, repeat, levels.size(), src.levels.back().size(), mo, s->size(), mp,
      mp / std::max(mo, 1e-9));
  std::printf("%s:   ours fitness %.3f inlier RMSE %.2f mm, %d iterations\n", name,
              ours.quality.fitness, ours.quality.inlier_rmse * 1000, ours.quality.iterations);
  if (truth) {
    double a, b, c, d;
    PoseError(ours.target_from_source, *truth, a, b);
    PoseError(theirs, *truth, c, d);
    std::printf("%s:   error vs truth: ours %.2f mm %.3f deg, PCL %.2f mm %.3f deg\n", name, a, b,
                c, d);
  } else {
    double a, b;
    PoseError(ours.target_from_source, theirs, a, b);
    std::printf("%s:   ours vs PCL differ by %.2f mm %.3f deg\n", name, a, b);
  }
}

// Preprocesses every view of a capture once (two workers, as the import does).
Result<std::vector<ProcessedView>> PreprocessAll(const std::string& dir,
                                                 const ImportOptions& opt,
                                                 CameraIntrinsics* k) {
  SOMKB_ASSIGN_OR_RETURN(Capture cap, Capture::Open(dir, opt.capture));
  *k = cap.intrinsics();
  std::vector<std::optional<ProcessedView>> out(cap.size());
  std::vector<Status> errors(cap.size());
  std::atomic<std::size_t> next{0};
  PreprocessOptions pre = opt.preprocess;
  pre.threads = 1;
  auto work = [&]() {
    for (std::size_t i; (i = next.fetch_add(1)) < cap.size();) {
      auto v = cap.LoadView(i);
      if (!v.ok()) {
        errors[i] = v.status();
        continue;
      }
      auto p = Preprocess(*v, pre);
      if (p.ok())
        out[i] = std::move(*p);
      else
        errors[i] = p.status();
    }
  };
  std::thread other(work);
  work();
  other.join();
  std::vector<ProcessedView> views;
  for (std::size_t i = 0; i < out.size(); ++i) {
    if (!errors[i].ok()) return errors[i];
    views.push_back(std::move(*out[i]));
  }
  return views;
}

// Registration variants on one preprocessed capture: ATE, loops kept and the
// rejected steps of each, so a change to the registration can be read beside
// the defaults without preprocessing again. Figures only.
void RegistrationVariants(const std::string& dir, bool verbose) {
  ImportOptions base;
  CameraIntrinsics k;
  const auto t0 = Clock::now();
  auto views = PreprocessAll(dir, base, &k);
  if (!views.ok()) {
    std::printf("variants: %s\n", views.status().ToString().c_str());
    return;
  }
  std::printf("variants: %zu views preprocessed in %.1f s\n", views->size(), Since(t0));
  std::vector<std::pair<std::string, ImportOptions>> variants;
  variants.emplace_back("defaults", base);
  auto add = [&](const std::string& name, auto&& change) {
    ImportOptions o = base;
    change(o);
    variants.emplace_back(name, o);
  };
  // The odometry model's parts, and the fixed prior it replaced.
  add("odometry not planar",
      [](ImportOptions& o) { o.odom_vertical_sigma = o.odom_tilt_sigma_deg = 0; });
  add("odometry without drift",
      [](ImportOptions& o) { o.odom_drift_per_m = o.odom_drift_deg_per_m = 0; });
  add("loop gate 2 chain sigmas", [](ImportOptions& o) { o.loop_gate_sigmas = 2.0; });
  add("appearance gate 3 chain sigmas", [](ImportOptions& o) { o.appearance_gate_sigmas = 3.0; });
  add("odometry 5 mm / 0.3 deg fixed", [](ImportOptions& o) {
    o.odom_sigma = 0.005;
    o.odom_sigma_deg = 0.3;
    o.odom_drift_per_m = o.odom_drift_deg_per_m = o.odom_vertical_sigma = o.odom_tilt_sigma_deg = 0;
  });
  for (const auto& [name, opt] : variants) {
    ImportReport r;
    const auto t1 = Clock::now();
    const Status st = RegisterViews(*views, k, opt, r);
    const double secs = Since(t1);
    if (!st.ok()) {
      std::printf("variants: %s: %s\n", name.c_str(), st.ToString().c_str());
      continue;
    }
    std::size_t loops = 0, kept = 0;
    std::string rejected;
    for (const auto& p : r.pairs) {
      if (p.loop) {
        ++loops;
        kept += p.accepted;
      } else if (!p.accepted) {
        rejected += " " + std::to_string(p.source) + "->" + std::to_string(p.target);
      }
    }
    std::printf(
        "variants: %-32s ATE %.2f mm, %zu/%zu loops kept, %d pruned, %.1f s; rejected steps:%s\n",
        name.c_str(), r.ate_rmse * 1000, kept, loops, r.pose_graph.pruned_edges, secs,
        rejected.c_str());
    if (!verbose || name != "defaults") continue;
    for (const auto& p : r.pairs) {
      if (!p.loop) continue;
      std::printf("variants:   loop %2zu->%2zu fitness %.3f rmse %.2f mm overlap %.2f it %d %s\n",
                  p.source, p.target, p.quality.fitness, p.quality.inlier_rmse * 1000,
                  p.quality.overlap, p.quality.iterations, p.accepted ? "kept" : "rejected");
    }
    std::vector<Eigen::Isometry3d> truth;
    for (const auto& f : r.frames) truth.push_back(*f.truth);
    // Per-view error after aligning the estimate onto the truth as ATE does.
    Eigen::Matrix3Xd a(3, r.poses.size()), b(3, r.poses.size());
    for (std::size_t i = 0; i < r.poses.size(); ++i) {
      a.col(static_cast<Eigen::Index>(i)) = r.poses[i].translation();
      b.col(static_cast<Eigen::Index>(i)) = truth[i].translation();
    }
    const Eigen::Matrix4d al = Eigen::umeyama(a, b, false);
    std::printf("variants:   per-view error (mm):");
    for (std::size_t i = 0; i < r.poses.size(); ++i) {
      const Eigen::Vector3d e = al.topLeftCorner<3, 3>() * a.col(static_cast<Eigen::Index>(i)) +
                                al.topRightCorner<3, 1>() - b.col(static_cast<Eigen::Index>(i));
      std::printf("%s%.0f", i % 10 == 0 ? " |" : " ", e.norm() * 1000);
    }
    std::printf("\n");
  }
}

// Per-view registration figures of one RegisterViews run.
struct SweepRun {
  double ate_mm = -1;
  double seconds = 0;
  std::size_t views = 0, unregistered = 0, rejected_steps = 0, loops_kept = 0, loops = 0;
  int dropped = 0;
};

SweepRun RunRegistration(const std::vector<ProcessedView>& views,
                         const CameraIntrinsics& k,
                         const ImportOptions& opt) {
  SweepRun out;
  ImportReport r;
  const auto t0 = Clock::now();
  const Status st = RegisterViews(views, k, opt, r);
  out.seconds = Since(t0);
  out.views = views.size();
  if (!st.ok()) {
    std::printf("sweep:   registration failed: %s\n", st.ToString().c_str());
    return out;
  }
  out.ate_mm = r.ate_rmse * 1000;
  out.unregistered = r.unregistered.size();
  out.dropped = r.pose_graph.pruned_edges;
  for (const auto& p : r.pairs) {
    if (p.loop) {
      ++out.loops;
      out.loops_kept += p.accepted;
    } else if (!p.accepted) {
      ++out.rejected_steps;
    }
  }
  return out;
}

// The registration of before issue 15, as the peer in the same run: one
// hypothesis per step, frustum loops only, no cycle check or robust kernel.
ImportOptions Legacy(ImportOptions o) {
  o.feature_hypotheses = false;
  o.appearance_loops = false;
  o.pose_graph.cycle_check = false;
  o.pose_graph.robust_loops = false;
  return o;
}

// Every k-th view of a preprocessed capture (what --stride k reads).
std::vector<ProcessedView> Strided(const std::vector<ProcessedView>& views, std::size_t k) {
  std::vector<ProcessedView> out;
  for (std::size_t i = 0; i < views.size(); i += k) out.push_back(views[i]);
  return out;
}

void PrintSummary(const char* name,
                  std::vector<double> ate,
                  std::size_t unregistered,
                  std::vector<double> secs) {
  if (ate.empty()) return;
  std::sort(ate.begin(), ate.end());
  std::printf(
      "sweep: %-34s median ATE %.1f mm, worst %.1f mm over %zu captures, %zu views "
      "unregistered; median wall %.1f s\n",
      name, Median(ate), ate.back(), ate.size(), unregistered, Median(secs));
}

// The seed sweep of issue 15: simulator captures (rendered once into `work`,
// reused when present) over seeds and both camera paths, imported with the
// pose guess and as wide baselines (every 4th view, no pose guess); then the
// real captures. Figures only: median and worst ATE and wall times.
int SeedSweep(const std::string& work,
              const std::vector<std::uint64_t>& seeds,
              int frames,
              const std::string& shared,
              bool before) {
  const auto sweep_start = Clock::now();
  struct Row {
    std::string name;
    std::vector<double> ate, secs;
    std::size_t unregistered = 0;
  };
  // Rows 0-3 as imported now, 4-7 the same with the registration of before.
  Row rows[8] = {{"sweep (pose guess)", {}, {}},
                 {"handheld (pose guess)", {}, {}},
                 {"sweep --stride 4 --no-pose-guess", {}, {}},
                 {"handheld --stride 4 --no-pose-guess", {}, {}},
                 {"before: sweep (pose guess)", {}, {}},
                 {"before: handheld (pose guess)", {}, {}},
                 {"before: sweep --stride 4 --no-pose-guess", {}, {}},
                 {"before: handheld --stride 4 --no-pose-guess", {}, {}}};
  // Seed by seed, both paths each, so a sweep cut short still covers both.
  for (const std::uint64_t seed : seeds) {
    for (int path = 0; path < 2; ++path) {
      const std::string tag = std::string(path == 0 ? "sweep" : "handheld") + "_" +
                              std::to_string(seed) + "_" + std::to_string(frames);
      const std::string dir = (fs::path(work) / tag).string();
      if (!fs::exists(fs::path(dir) / "rgb.txt")) {
        SimulatorOptions so;
        so.out = dir;
        so.frames = frames;
        so.kitchen.seed = seed;
        so.interactions = 0;
        so.overwrite = true;
        so.path = path == 0 ? CameraPathKind::kSweep : CameraPathKind::kHandheld;
        auto made = SimulateCapture(so);
        if (!made.ok()) {
          std::printf("sweep: %s: simulate failed: %s\n", tag.c_str(),
                      made.status().ToString().c_str());
          continue;
        }
      }
      ImportOptions opt;
      CameraIntrinsics k;
      const auto t0 = Clock::now();
      auto views = PreprocessAll(dir, opt, &k);
      const double pre_s = Since(t0);
      if (!views.ok()) {
        std::printf("sweep: %s: %s\n", tag.c_str(), views.status().ToString().c_str());
        continue;
      }
      const SweepRun full = RunRegistration(*views, k, opt);
      ImportOptions wide = opt;
      wide.use_pose_guess = false;
      const std::vector<ProcessedView> strided = Strided(*views, 4);
      const SweepRun w = RunRegistration(strided, k, wide);
      SweepRun old_full, old_w;
      if (before) {
        old_full = RunRegistration(*views, k, Legacy(opt));
        old_w = RunRegistration(strided, k, Legacy(wide));
      }
      std::printf(
          "sweep: %-16s %zu views: ATE %6.1f mm (preprocess %.1f s + register %.1f s), %zu "
          "rejected steps, %zu/%zu loops, %d dropped, %zu unregistered | stride 4 no guess: %zu "
          "views ATE %6.1f mm (%.1f s), %zu rejected steps, %zu/%zu loops, %d dropped, %zu "
          "unregistered\n",
          tag.c_str(), full.views, full.ate_mm, pre_s, full.seconds, full.rejected_steps,
          full.loops_kept, full.loops, full.dropped, full.unregistered, w.views, w.ate_mm,
          w.seconds, w.rejected_steps, w.loops_kept, w.loops, w.dropped, w.unregistered);
      if (before) {
        std::printf(
            "sweep: %-16s before: ATE %6.1f mm (%.1f s) | stride 4 no guess: ATE %6.1f mm "
            "(%.1f s)\n",
            tag.c_str(), old_full.ate_mm, old_full.seconds, old_w.ate_mm, old_w.seconds);
        rows[4 + path].ate.push_back(old_full.ate_mm);
        rows[4 + path].secs.push_back(pre_s + old_full.seconds);
        rows[6 + path].ate.push_back(old_w.ate_mm);
        rows[6 + path].secs.push_back(old_w.seconds);
      }
      std::fflush(stdout);
      rows[path].ate.push_back(full.ate_mm);
      rows[path].secs.push_back(pre_s + full.seconds);
      rows[path].unregistered += full.unregistered;
      rows[2 + path].ate.push_back(w.ate_mm);
      rows[2 + path].secs.push_back(w.seconds);
      rows[2 + path].unregistered += w.unregistered;
    }
  }
  for (const Row& r : rows) PrintSummary(r.name.c_str(), r.ate, r.unregistered, r.secs);
  std::printf(
      "sweep: simulator captures done in %.0f s wall (rendering included when not cached)\n",
      Since(sweep_start));
  std::fflush(stdout);
  // Real captures.
  const std::string data = shared + "/data";
  const std::string tum = data + "/tum_fr1_desk";
  if (fs::exists(tum)) {
    ImportOptions opt;
    CameraIntrinsics k;
    const auto t0 = Clock::now();
    auto views = PreprocessAll(tum, opt, &k);
    if (views.ok()) {
      const SweepRun r = RunRegistration(*views, k, opt);
      const SweepRun old = before ? RunRegistration(*views, k, Legacy(opt)) : SweepRun{};
      std::printf(
          "sweep: tum_fr1_desk %zu views: ATE %.1f mm (goal <= 5; before %.1f mm), %zu "
          "unregistered, %.1f s\n",
          r.views, r.ate_mm, old.ate_mm, r.unregistered, Since(t0));
    }
  } else {
    std::printf("sweep: tum_fr1_desk skipped, %s not found\n", tum.c_str());
  }
  const std::string mrpt = data + "/mrpt_pbmap";
  if (fs::exists(fs::path(mrpt) / "poses.txt")) {
    const std::vector<Eigen::Isometry3d> ref = bench::ReadRefPoses(mrpt + "/poses.txt");
    ImportOptions opt;
    CameraIntrinsics k;
    const auto t0 = Clock::now();
    auto views = PreprocessAll(mrpt, opt, &k);
    for (int variant = 0; variant < (before ? 2 : 1) && views.ok() && views->size() == ref.size();
         ++variant) {
      ImportReport r;
      const Status st = RegisterViews(*views, k, variant == 0 ? opt : Legacy(opt), r);
      const char* label = variant == 0 ? "mrpt_pbmap" : "mrpt_pbmap before";
      if (!st.ok()) {
        std::printf("sweep: %s: %s\n", label, st.ToString().c_str());
      } else {
        std::printf(
            "sweep: %s %zu views (%.1f s), %zu unregistered; error per view "
            "against poses.txt (relative to view 0; goal <= 2 deg, <= 30 mm):",
            label, r.poses.size(), Since(t0), r.unregistered.size());
        for (std::size_t i = 1; i < r.poses.size(); ++i) {
          double mm = 0, deg = 0;
          PoseError(r.poses[0].inverse() * r.poses[i], ref[0].inverse() * ref[i], mm, deg);
          std::printf(" %zu: %.1f deg %.0f mm;", i, deg, mm);
        }
        std::printf("\n");
        for (const auto& p : r.pairs) {
          if (variant != 0) break;
          std::printf("sweep:   mrpt %zu -> %zu%s fitness %.3f rmse %.1f mm %s\n", p.source,
                      p.target, p.loop ? " (loop)" : "", p.quality.fitness,
                      p.quality.inlier_rmse * 1000, p.accepted ? "accepted" : "rejected");
        }
      }
    }
    if (!views.ok() || views->size() != ref.size()) {
      std::printf("sweep: mrpt_pbmap: %s\n", views.ok() ? "view count differs from poses.txt"
                                                        : views.status().ToString().c_str());
    }
  } else {
    std::printf("sweep: mrpt_pbmap skipped, %s not found\n", mrpt.c_str());
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::string shared = SOMKB_SHARED_DIR;
  std::string sim, make_sim;
  int repeat = 3;
  bool smoke = false;
  bool sim_only = false;
  std::string variants;
  bool verbose = false;
  std::string sweep_dir;
  bool before = true;
  std::vector<std::uint64_t> seeds = {1, 2, 3, 4, 5, 11, 17, 23, 37, 42};
  int sweep_frames = 60;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--shared" && i + 1 < argc)
      shared = argv[++i];
    else if (a == "--sim" && i + 1 < argc)
      sim = argv[++i];
    else if (a == "--make-sim" && i + 1 < argc)
      make_sim = argv[++i];
    else if (a == "--repeat" && i + 1 < argc)
      repeat = std::max(1, std::atoi(argv[++i]));
    else if (a == "--smoke")
      smoke = true;
    else if (a == "--sim-only")
      sim_only = true;
    else if (a == "--variants" && i + 1 < argc)
      variants = argv[++i];
    else if (a == "--verbose")
      verbose = true;
    else if (a == "--seed-sweep" && i + 1 < argc)
      sweep_dir = argv[++i];
    else if (a == "--no-before")
      before = false;
    else if (a == "--seeds" && i + 1 < argc) {
      seeds.clear();
      for (std::string list = argv[++i]; !list.empty();) {
        const std::size_t comma = list.find(',');
        seeds.push_back(std::strtoull(list.substr(0, comma).c_str(), nullptr, 10));
        list = comma == std::string::npos ? "" : list.substr(comma + 1);
      }
    } else if (a == "--frames" && i + 1 < argc)
      sweep_frames = std::max(4, std::atoi(argv[++i]));
    else {
      std::fprintf(stderr,
                   "usage: import_figures [--shared DIR] [--sim CAPTURE] [--make-sim DIR] "
                   "[--repeat N] [--smoke] [--sim-only] [--variants CAPTURE [--verbose]] "
                   "[--seed-sweep WORKDIR [--seeds 1,2,..] [--frames N] [--no-before]]\n");
      return 2;
    }
  }
  if (smoke) repeat = 1;
  std::printf("load average at start: %s (%ld cores online)\n", LoadAverage().c_str(),
              sysconf(_SC_NPROCESSORS_ONLN));
  if (!sweep_dir.empty()) {
    const int rc = SeedSweep(sweep_dir, seeds, sweep_frames, shared, before);
    std::printf("load average at end: %s\n", LoadAverage().c_str());
    return rc;
  }
  if (!variants.empty()) {
    RegistrationVariants(variants, verbose);
    std::printf("load average at end: %s\n", LoadAverage().c_str());
    return 0;
  }
  if (!make_sim.empty()) {
    if (!fs::exists(fs::path(make_sim) / "rgb.txt")) {
      SimulatorOptions so;
      so.out = make_sim;
      so.interactions = 0;
      if (smoke) {
        so.frames = 4;
        so.intrinsics.width = 160;
        so.intrinsics.height = 120;
        so.intrinsics.fx = so.intrinsics.fy = 131.25;
        so.intrinsics.cx = 79.5;
        so.intrinsics.cy = 59.5;
      }
      const auto t0 = Clock::now();
      auto made = SimulateCapture(so);
      if (!made.ok()) {
        std::printf("sim: simulate failed: %s\n", made.status().ToString().c_str());
        return 1;
      }
      std::printf("sim: rendered %d frames into %s in %.1f s\n", made->frames, make_sim.c_str(),
                  Since(t0));
    }
    sim = make_sim;
  }
  if (!sim.empty()) {
    // In a child process, so that its peak memory is the import's alone.
    std::fflush(stdout);
    const pid_t child = fork();
    if (child == 0) {
      ImportOptions opt;
      ImportFigure("sim", sim, opt);
      std::fflush(stdout);
      _exit(0);
    }
    int status = 0;
    rusage ru{};
    if (child > 0 && wait4(child, &status, 0, &ru) == child) {
      std::printf("sim: import process peak RSS %.0f MB (goal < 2048 MB), CPU %.1f s\n",
                  static_cast<double>(ru.ru_maxrss) / 1024.0,
                  static_cast<double>(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
                      1e-6 * static_cast<double>(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec));
    }
  }
  if (sim_only) return 0;
  const std::string data = shared + "/data";
  const std::string tum = data + "/tum_fr1_desk";
  const std::string pairwise = data + "/pcl_data/pairwise";
  if (fs::exists(tum)) {
    ImportOptions opt;
    if (smoke) opt.capture.max_frames = 3;
    ImportFigure("tum_fr1_desk", tum, opt);
    // ICP pair frame 0 -> frame 8 against the mocap truth.
    auto cap = Capture::Open(tum);
    if (cap.ok() && cap->size() >= 9 && !smoke) {
      PreprocessOptions po;
      po.icp_levels = {0.04, 0.02, 0.01};
      auto v0 = cap->LoadView(0), v8 = cap->LoadView(8);
      if (v0.ok() && v8.ok()) {
        auto p0 = Preprocess(*v0, po), p8 = Preprocess(*v8, po);
        if (p0.ok() && p8.ok()) {
          const Eigen::Isometry3d truth = v0->info.truth->inverse() * *v8->info.truth;
          IcpVersusPcl("tum 8->0", *p8, *p0, po.icp_levels, Eigen::Isometry3d::Identity(), &truth,
                       repeat, 0.05);
        }
      }
    }
  } else {
    std::printf("tum_fr1_desk: skipped, %s not found\n", tum.c_str());
  }
  if (fs::exists(pairwise)) {
    ImportOptions opt;
    if (smoke) opt.capture.max_frames = 2;
    auto t0 = Clock::now();
    auto r = ImportCapture(pairwise, opt);
    if (r.ok()) {
      std::printf("pairwise: %zu views registered in %.2f s\n", r->poses.size(), Since(t0));
      for (const auto& p : r->pairs) {
        std::printf("pairwise:   %zu -> %zu%s fitness %.3f inlier RMSE %.2f mm overlap %.2f %s\n",
                    p.source + 1, p.target + 1, p.loop ? " (loop)" : "", p.quality.fitness,
                    p.quality.inlier_rmse * 1000, p.quality.overlap,
                    p.accepted ? "accepted" : "rejected");
      }
    } else {
      std::printf("pairwise: import failed: %s\n", r.status().ToString().c_str());
    }
    if (!smoke) {
      auto cap = Capture::Open(pairwise);
      PreprocessOptions po;
      po.icp_levels = {0.04, 0.02, 0.01};
      auto a = cap->LoadView(0), b = cap->LoadView(1);
      if (a.ok() && b.ok()) {
        auto pa = Preprocess(*a, po), pb = Preprocess(*b, po);
        if (pa.ok() && pb.ok()) {
          IcpVersusPcl("pairwise 2->1", *pb, *pa, po.icp_levels, Eigen::Isometry3d::Identity(),
                       nullptr, repeat, 0.05);
        }
      }
    }
  } else {
    std::printf("pairwise: skipped, %s not found\n", pairwise.c_str());
  }
  // ICP on a consecutive simulated pair from the odometry guess, both against the truth.
  if (!sim.empty() && !smoke) {
    auto cap = Capture::Open(sim);
    if (cap.ok() && cap->size() > 21 && cap->has_pose_guess()) {
      PreprocessOptions po;
      po.icp_levels = {0.04, 0.02, 0.01};
      auto a = cap->LoadView(20), b = cap->LoadView(21);
      if (a.ok() && b.ok()) {
        auto pa = Preprocess(*a, po), pb = Preprocess(*b, po);
        if (pa.ok() && pb.ok()) {
          const Eigen::Isometry3d truth = a->info.truth->inverse() * *b->info.truth;
          const Eigen::Isometry3d guess = a->info.pose_guess->inverse() * *b->info.pose_guess;
          double gmm = 0, gdeg = 0;
          PoseError(guess, truth, gmm, gdeg);
          std::printf("sim 22->21: odometry guess off by %.2f mm %.3f deg\n", gmm, gdeg);
          IcpVersusPcl("sim 22->21", *pb, *pa, po.icp_levels, guess, &truth, repeat, 0.05);
        }
      }
    }
  }
  std::printf("load average at end: %s\n", LoadAverage().c_str());
  return 0;
}
