// SPDX-License-Identifier: BSD-3-Clause
//
// The import pipeline: stream views through preprocessing (two workers, one
// full-resolution view each), chain them by ICP from the pose guess (or from
// ORB features when there is none; the steps in parallel), add ICP edges between non-neighbouring
// views whose frusta overlap, optimise the pose graph, and write the merged
// cloud and trajectory only when every stage succeeded.
#include "somkb/mapping/import.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <thread>

namespace somkb::mapping {
namespace fs = std::filesystem;
namespace {

using Clock = std::chrono::steady_clock;
using Mat6 = Eigen::Matrix<double, 6, 6>;

double Seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

double AngleDeg(const Eigen::Isometry3d& t) {
  return Eigen::AngleAxisd(t.linear()).angle() * 180.0 / M_PI;
}

// ICP information as if from ~100 independent points at the pair's RMSE (at
// least 5 mm): well-constrained directions get ~1 mm sigma, directions a
// planar scene cannot fix keep almost none, so odometry priors pin those.
Mat6 EdgeInformation(const PairResult& r, std::size_t source_points) {
  const double inliers = std::max(1.0, r.quality.fitness * static_cast<double>(source_points));
  const double sigma = std::max(0.005, r.quality.inlier_rmse);
  Mat6 info = r.information * (100.0 / inliers / (sigma * sigma));
  info += Mat6::Identity() * 1.0;
  return info;
}

// Information of the pose guess between consecutive views as an edge, in the
// frame of view j (where the pose graph measures an edge's error): yaw and
// horizontal translation about the guess's world z, their sigmas growing with
// the step's travel; height and tilt with their own sigmas when set.
Mat6 OdometryInformation(const Eigen::Isometry3d& guess_i,
                         const Eigen::Isometry3d& guess_j,
                         const ImportOptions& o) {
  const double travel = (guess_j.translation() - guess_i.translation()).norm();
  const double deg = M_PI / 180.0;
  const double st = std::hypot(o.odom_sigma, o.odom_drift_per_m * travel);
  const double syaw = std::hypot(o.odom_sigma_deg, o.odom_drift_deg_per_m * travel) * deg;
  const double sz = o.odom_vertical_sigma > 0 ? o.odom_vertical_sigma : st;
  const double stilt = o.odom_tilt_sigma_deg > 0 ? o.odom_tilt_sigma_deg * deg : syaw;
  // World axes seen from view j.
  const Eigen::Matrix3d rt = guess_j.linear().transpose();
  const Eigen::Vector3d up = rt.col(2);
  const Eigen::Matrix3d horizontal = Eigen::Matrix3d::Identity() - up * up.transpose();
  Mat6 info = Mat6::Zero();
  info.topLeftCorner<3, 3>() = up * up.transpose() / (syaw * syaw) + horizontal / (stilt * stilt);
  info.bottomRightCorner<3, 3>() = up * up.transpose() / (sz * sz) + horizontal / (st * st);
  return info;
}

// The odometry model's sigmas weigh pose-graph edges: a zero per-step sigma
// would be an infinitely stiff edge.
Status ValidateOdometryModel(const ImportOptions& o) {
  auto bad = [](const char* what, const char* flag, double v, const char* need) {
    return InvalidArgumentError(std::string("import: ") + what + " is " + std::to_string(v) +
                                ", it must be " + need + " (" + flag + ")");
  };
  if (!(o.odom_sigma > 0))
    return bad("odom_sigma", "--odom-sigma, metres per step", o.odom_sigma, "> 0");
  if (!(o.odom_sigma_deg > 0))
    return bad("odom_sigma_deg", "--odom-sigma-deg, degrees per step", o.odom_sigma_deg, "> 0");
  if (!(o.odom_drift_per_m >= 0))
    return bad("odom_drift_per_m", "--odom-drift-per-m", o.odom_drift_per_m, ">= 0");
  if (!(o.odom_drift_deg_per_m >= 0))
    return bad("odom_drift_deg_per_m", "--odom-drift-deg-per-m", o.odom_drift_deg_per_m, ">= 0");
  if (!(o.loop_gate_sigmas >= 0))
    return bad("loop_gate_sigmas", "--loop-gate-sigmas, 0 = off", o.loop_gate_sigmas, ">= 0");
  return Status::Ok();
}

bool Trusted(const PairQuality& q, const ImportOptions& o) {
  return q.fitness >= o.min_pair_fitness && q.inlier_rmse <= o.max_pair_rmse;
}

// Stages 2-4 of ImportCapture on preprocessed views (see import.h).
Status RegisterViewsImpl(const std::vector<ProcessedView>& views,
                         const CameraIntrinsics& intrinsics,
                         const ImportOptions& options,
                         ImportReport& report,
                         Clock::time_point start) {
  auto report_progress = [&](const char* stage, std::size_t done, std::size_t total) {
    if (options.progress) options.progress({stage, done, total, Seconds(start)});
  };
  if (views.empty()) return InvalidArgumentError("import: no views to register");
  report.frames.clear();
  report.pairs.clear();
  report.unregistered.clear();
  report.detached_groups.clear();
  report.pose_graph = {};
  report.ate_rmse = report.guess_ate_rmse = -1.0;
  for (const auto& v : views) report.frames.push_back(v.info);
  const int workers = std::max(1, options.preprocess.threads);
  const std::vector<double>& voxels = options.preprocess.icp_levels;
  const std::size_t n = views.size();
  // A pose guess that never moves is no guess: PCL's OpenNI grabber writes the
  // same VIEWPOINT into every frame, and gating ICP by it would reject all motion.
  const bool all_have_guess = std::all_of(views.begin(), views.end(), [](const ProcessedView& v) {
    return v.info.pose_guess.has_value();
  });
  const bool guess_moves =
      all_have_guess && std::any_of(views.begin(), views.end(), [&](const ProcessedView& v) {
        return !v.info.pose_guess->isApprox(*views.front().info.pose_guess, 1e-9);
      });
  const bool guess = options.use_pose_guess && all_have_guess && (n < 2 || guess_moves);
  // Without a usable guess the first view's VIEWPOINT still orients the map.
  // (A plain pose and a flag: GCC 12 misreads an optional here as maybe-uninitialised.)
  const Eigen::Isometry3d origin =
      all_have_guess ? *views.front().info.pose_guess : Eigen::Isometry3d::Identity();

  // 2. Odometry chain: view i registered onto view i-1.
  std::vector<Eigen::Isometry3d> poses(n, Eigen::Isometry3d::Identity());
  if (options.use_pose_guess && all_have_guess) poses[0] = origin;
  std::vector<PoseEdge> edges;
  // Odometry variance accumulated along the chain (m^2, deg^2): a loop may
  // correct its chained guess by a few of these sigmas (loop_gate_sigmas).
  std::vector<double> chain_var_t(n, 0.0), chain_var_deg(n, 0.0);
  const bool robust = options.feature_hypotheses;
  // A result that a pose guess `guess_rel` (when given) makes plausible and
  // whose quality is trusted.
  auto acceptable = [&](const PairResult& r, const Eigen::Isometry3d* guess_rel, double scale) {
    if (!Trusted(r.quality, options)) return false;
    if (!guess_rel) return true;
    const Eigen::Isometry3d corr = guess_rel->inverse() * r.target_from_source;
    return corr.translation().norm() < options.max_guess_correction * scale &&
           AngleDeg(corr) < options.max_guess_correction_deg * scale;
  };
  // Hypotheses are ranked acceptable first, then by fitness, then by RMSE.
  auto better = [&](const PairResult& a, bool a_ok, const PairResult& b, bool b_ok) {
    if (a_ok != b_ok) return a_ok;
    if (std::abs(a.quality.fitness - b.quality.fitness) > 0.05)
      return a.quality.fitness > b.quality.fitness;
    return a.quality.inlier_rmse < b.quality.inlier_rmse;
  };
  // Without a pose guess, a result must keep most of a convincing feature
  // fit's inliers together: ICP from no motion slides along a wall or a row of
  // fronts to a fit as good as the true one, the features' texture does not.
  auto keeps_features = [&](const FeatureFit* fit, const Eigen::Isometry3d& t) {
    if (!fit || fit->inliers < options.min_feature_support) return true;
    int kept = 0;
    for (std::size_t k = 0; k < fit->source_points.size(); ++k)
      kept += (t * fit->source_points[k] - fit->target_points[k]).norm() < 0.05;
    return 2 * kept >= fit->inliers;
  };
  // ICP of source onto target from each hypothesis in turn, stopping at the
  // first acceptable one; the best result and whether it is acceptable. ICP
  // from the feature fit keeps the fit's inliers as anchors.
  auto register_pair = [&](std::size_t src, std::size_t tgt,
                           const std::vector<Eigen::Isometry3d>& inits,
                           const Eigen::Isometry3d* guess_rel, double scale,
                           std::optional<PairResult>& best, const FeatureFit* fit = nullptr) {
    bool best_ok = false;
    for (const auto& init : inits) {
      IcpAnchors anchors;
      const IcpAnchors* ap = nullptr;
      if (fit && init.isApprox(fit->target_from_source, 1e-12)) {
        anchors.source = fit->source_points;
        anchors.target = fit->target_points;
        ap = &anchors;
      }
      auto r =
          RegisterPointToPlane(views[src].levels, views[tgt].levels, voxels, init, options.icp, ap);
      if (!r.ok()) continue;
      const bool ok = acceptable(*r, guess_rel, scale) &&
                      (guess_rel || keeps_features(fit, r->target_from_source));
      if (!best || better(*r, ok, *best, best_ok)) {
        best = *r;
        best_ok = ok;
      }
      if (best_ok) break;
    }
    return best_ok;
  };
  auto feature_fit = [&](std::size_t src, std::size_t tgt,
                         int min_inliers) -> std::optional<FeatureFit> {
    auto f = FitFeatures(views[src].features, views[tgt].features, min_inliers);
    if (f && f->target_from_source.translation().norm() < 1.0 &&
        AngleDeg(f->target_from_source) < 60)
      return f;
    return std::nullopt;
  };
  // Each step's ICP starts from the pose guess, features of the two views or
  // no motion, never from the previous step's result, so the steps run on the
  // workers in parallel; chaining them (and the fallbacks that need the
  // chain) below is sequential.
  std::vector<std::vector<Eigen::Isometry3d>> step_inits(n);
  std::vector<std::optional<PairResult>> step_best(n);
  std::vector<char> step_ok(n, 0);
  std::vector<std::optional<FeatureFit>> step_fit(n);
  {
    std::atomic<std::size_t> snext{1}, sdone{0};
    auto step_work = [&](bool main_thread) {
      for (;;) {
        const std::size_t i = snext.fetch_add(1);
        if (i >= n) break;
        std::vector<Eigen::Isometry3d>& inits = step_inits[i];
        std::optional<PairResult>& best = step_best[i];
        if (!robust) {
          // The single-hypothesis chain of before.
          if (guess) {
            inits.push_back(views[i - 1].info.pose_guess->inverse() * *views[i].info.pose_guess);
          } else {
            auto f = FeatureGuess(views[i].features, views[i - 1].features);
            if (f && f->translation().norm() < 0.5 && AngleDeg(*f) < 30) inits.push_back(*f);
            inits.push_back(Eigen::Isometry3d::Identity());
          }
          for (const auto& init : inits) {
            auto r = RegisterPointToPlane(views[i].levels, views[i - 1].levels, voxels, init,
                                          options.icp);
            if (r.ok() && (!best || r->quality.fitness > best->quality.fitness)) best = *r;
            if (best && Trusted(best->quality, options)) break;
          }
        } else {
          std::optional<Eigen::Isometry3d> g;
          if (guess) {
            g = views[i - 1].info.pose_guess->inverse() * *views[i].info.pose_guess;
            inits.push_back(*g);
          }
          const Eigen::Isometry3d* gp = g ? &*g : nullptr;
          step_ok[i] = register_pair(i, i - 1, inits, gp, 1.0, best);
          if (!step_ok[i]) {
            // The guess (if any) was unconvincing: features, then no motion.
            std::vector<Eigen::Isometry3d> more;
            step_fit[i] = feature_fit(i, i - 1, options.min_step_feature_inliers);
            if (step_fit[i]) more.push_back(step_fit[i]->target_from_source);
            if (!guess) more.push_back(Eigen::Isometry3d::Identity());
            inits.insert(inits.end(), more.begin(), more.end());
            step_ok[i] =
                register_pair(i, i - 1, more, gp, 1.0, best, step_fit[i] ? &*step_fit[i] : nullptr);
          }
          if (inits.empty()) inits.push_back(Eigen::Isometry3d::Identity());
        }
        const std::size_t d = sdone.fetch_add(1) + 1;
        // The last step is reported once, after the join, whichever thread did it.
        if (main_thread && d < n - 1) report_progress("odometry", d, n - 1);
      }
    };
    std::vector<std::thread> pool;
    for (int w = 1; w < workers && static_cast<std::size_t>(w) + 1 < n; ++w)
      pool.emplace_back(step_work, false);
    step_work(true);
    for (auto& t : pool) t.join();
    if (n > 1) report_progress("odometry", n - 1, n - 1);
  }
  // Views reached by an accepted ICP edge (or odometry), by component: the
  // largest component anchors the map (anchor_root below); a view outside it
  // has only a predicted pose.
  std::vector<std::size_t> component(n);
  for (std::size_t i = 0; i < n; ++i) component[i] = i;
  auto find = [&](std::size_t v) {
    while (component[v] != v) v = component[v] = component[component[v]];
    return v;
  };
  auto unite = [&](std::size_t a, std::size_t b) {
    a = find(a);
    b = find(b);
    if (a != b) component[std::max(a, b)] = std::min(a, b);
  };
  auto component_size = [&](std::size_t root) {
    std::size_t s = 0;
    for (std::size_t v = 0; v < n; ++v) s += find(v) == root;
    return s;
  };
  // The largest component (the earliest of equals) anchors the map.
  auto anchor_root = [&]() {
    std::size_t best = find(0), best_size = component_size(best);
    for (std::size_t v = 1; v < n; ++v) {
      if (find(v) != v) continue;
      const std::size_t s = component_size(v);
      if (s > best_size) {
        best = v;
        best_size = s;
      }
    }
    return best;
  };
  std::vector<char> has_icp_edge(n, 0);
  std::vector<Eigen::Isometry3d> step_motion(n, Eigen::Isometry3d::Identity());
  for (std::size_t i = 1; i < n; ++i) {
    const std::vector<Eigen::Isometry3d>& inits = step_inits[i];
    std::optional<PairResult>& best = step_best[i];
    ImportPair pair{i, i - 1, false, false, {}};
    PoseEdge edge;
    edge.i = i - 1;
    edge.j = i;
    bool accepted = false;
    std::optional<Eigen::Isometry3d> g;
    if (guess) g = views[i - 1].info.pose_guess->inverse() * *views[i].info.pose_guess;
    if (!robust) {
      // With a pose guess, ICP may only correct it by what odometry can drift per
      // step: larger jumps are slides along repeated structure (cabinet fronts).
      bool plausible = best.has_value();
      if (best && guess) {
        const Eigen::Isometry3d corr = inits.front().inverse() * best->target_from_source;
        plausible = corr.translation().norm() < options.max_guess_correction &&
                    AngleDeg(corr) < options.max_guess_correction_deg;
      }
      accepted = best && plausible && Trusted(best->quality, options);
    } else {
      accepted = step_ok[i];
      // Constant velocity: the previous step's motion, when it was registered.
      if (!accepted && i >= 2 && edges.size() > 0 && has_icp_edge[i - 1]) {
        const Eigen::Isometry3d* gp = g ? &*g : nullptr;
        accepted = register_pair(i, i - 1, {step_motion[i - 1]}, gp, 1.0, best,
                                 step_fit[i] ? &*step_fit[i] : nullptr);
      }
    }
    if (best) {
      best->quality.overlap =
          FrustumOverlap(views[i].levels.front(), best->target_from_source, intrinsics,
                         options.preprocess.min_depth, options.preprocess.max_depth);
      pair.quality = best->quality;
    }
    // The motion this step predicts, for the fallbacks: the guess, else
    // constant velocity.
    const Eigen::Isometry3d predicted = g ? *g : step_motion[i - 1];
    bool chained = false;
    if (accepted) {
      pair.accepted = true;
      edge.i_from_j = best->target_from_source;
      edge.information = EdgeInformation(*best, views[i].levels.back().size());
      chained = true;
      has_icp_edge[i] = has_icp_edge[i - 1] = 1;
      unite(i, i - 1);
    } else if (robust) {
      // Skip: register onto an earlier view (a blank or blurred view between).
      for (int back = 2; back <= options.max_skip && static_cast<std::size_t>(back) <= i; ++back) {
        const std::size_t t = i - static_cast<std::size_t>(back);
        // Without a guess only onto a registered view (view 0 counts until a
        // step fails on it): an edge onto a view nothing registered would
        // register it by proxy. (With a guess the chain is whole anyway.)
        if (!guess && t != 0 && !has_icp_edge[t]) continue;
        const Eigen::Isometry3d pred = poses[i - 1] * predicted;
        std::vector<Eigen::Isometry3d> hyp;
        std::optional<Eigen::Isometry3d> gt;
        if (guess) {
          gt = views[t].info.pose_guess->inverse() * *views[i].info.pose_guess;
          hyp.push_back(*gt);
        } else {
          hyp.push_back(poses[t].inverse() * pred);
        }
        const std::optional<FeatureFit> f = feature_fit(i, t, options.min_step_feature_inliers);
        // Without a guess the chained prediction may be what is wrong: features first.
        if (f) hyp.insert(guess ? hyp.end() : hyp.begin(), f->target_from_source);
        std::optional<PairResult> sk;
        if (register_pair(i, t, hyp, gt ? &*gt : nullptr, 1.0 + 0.5 * back, sk,
                          f ? &*f : nullptr)) {
          ImportPair sp{i, t, false, true, sk->quality};
          sp.quality.overlap =
              FrustumOverlap(views[i].levels.front(), sk->target_from_source, intrinsics,
                             options.preprocess.min_depth, options.preprocess.max_depth);
          report.pairs.push_back(pair);  // the failed step, then the skip that replaced it
          pair = sp;
          edge.i = t;
          edge.i_from_j = sk->target_from_source;
          edge.information = EdgeInformation(*sk, views[i].levels.back().size());
          chained = true;
          has_icp_edge[i] = has_icp_edge[t] = 1;
          unite(i, t);
          break;
        }
      }
    }
    if (!chained && (guess || !robust)) {
      // Keep the chain connected with the pose guess (or, before, no motion). A pose
      // guess is odometry, as good here as on the steps ICP accepted, so it
      // gets the same per-step weight: a near-nothing edge would leave the
      // views after a rejected step (a sweep's base move) free to slide.
      edge.i_from_j = inits.front();
      edge.information = guess ? OdometryInformation(*views[i - 1].info.pose_guess,
                                                     *views[i].info.pose_guess, options)
                               : Mat6::Identity();
      chained = true;
      unite(i, i - 1);
    }
    report.pairs.push_back(pair);
    if (chained) {
      edges.push_back(edge);
      poses[i] = poses[edge.i] * edge.i_from_j;
    } else {
      // Nothing registered this view: a predicted pose, no edge. It starts a
      // component of its own, which a loop may attach later.
      poses[i] = poses[i - 1] * predicted;
    }
    step_motion[i] = poses[i - 1].inverse() * poses[i];
    if (guess) {
      const double travel =
          (views[i].info.pose_guess->translation() - views[i - 1].info.pose_guess->translation())
              .norm();
      const double st = std::hypot(options.odom_sigma, options.odom_drift_per_m * travel);
      const double sd = std::hypot(options.odom_sigma_deg, options.odom_drift_deg_per_m * travel);
      chain_var_t[i] = chain_var_t[i - 1] + st * st;
      chain_var_deg[i] = chain_var_deg[i - 1] + sd * sd;
    }
    if (guess && pair.accepted) {
      PoseEdge prior;
      prior.i = i - 1;
      prior.j = i;
      prior.i_from_j = *g;
      prior.information =
          OdometryInformation(*views[i - 1].info.pose_guess, *views[i].info.pose_guess, options);
      edges.push_back(prior);
    }
  }

  // 3. Loop edges between overlapping non-neighbours (and, by appearance,
  // between any views), then the pose graph.
  if (options.loop_closure && n > 2) {
    struct Cand {
      std::size_t src, tgt;
      double overlap;
      bool appearance = false;
      std::optional<Eigen::Isometry3d> init;
    };
    std::vector<Cand> cands;
    for (std::size_t i = 2; i < n; ++i) {
      std::vector<Cand> mine;
      for (std::size_t j = 0; j + 1 < i; ++j) {
        // Chained poses only compare within a component.
        if (robust && find(i) != find(j)) continue;
        const double ov =
            FrustumOverlap(views[i].levels.front(), poses[j].inverse() * poses[i], intrinsics,
                           options.preprocess.min_depth, options.preprocess.max_depth);
        if (ov >= options.min_loop_overlap) mine.push_back({i, j, ov, false, std::nullopt});
      }
      std::sort(mine.begin(), mine.end(),
                [](const Cand& a, const Cand& b) { return a.overlap > b.overlap; });
      // Spread the picks over time: a pick must be 5 views from the others.
      std::vector<std::size_t> picked;
      for (const auto& c : mine) {
        if (static_cast<int>(picked.size()) >= options.max_loops_per_view) break;
        bool near = c.tgt + 1 >= i;
        for (std::size_t p : picked) near = near || (c.tgt > p ? c.tgt - p : p - c.tgt) < 5;
        if (near) continue;
        picked.push_back(c.tgt);
        cands.push_back(c);
      }
    }
    // Appearance candidates: scored over all earlier non-neighbours on the
    // workers, the best few per view kept unless frustum overlap chose them.
    std::vector<Cand> appearance;
    if (robust && options.appearance_loops) {
      std::vector<std::vector<int>> score(n);
      std::atomic<std::size_t> anext{2};
      auto score_work = [&]() {
        for (;;) {
          const std::size_t i = anext.fetch_add(1);
          if (i >= n) break;
          score[i].assign(i, 0);
          if (views[i].features.points.empty()) continue;
          for (std::size_t j = 0; j + 1 < i; ++j)
            score[i][j] = AppearanceMatches(views[i].features, views[j].features, 300);
        }
      };
      {
        std::vector<std::thread> pool;
        for (int w = 1; w < workers; ++w) pool.emplace_back(score_work);
        score_work();
        for (auto& t : pool) t.join();
      }
      for (std::size_t i = 2; i < n; ++i) {
        std::vector<std::size_t> order;
        for (std::size_t j = 0; j + 1 < i; ++j)
          if (score[i][j] >= options.min_appearance_matches) order.push_back(j);
        std::sort(order.begin(), order.end(),
                  [&](std::size_t a, std::size_t b) { return score[i][a] > score[i][b]; });
        int taken = 0;
        for (std::size_t j : order) {
          if (taken >= options.appearance_candidates) break;
          const bool dup = std::any_of(cands.begin(), cands.end(),
                                       [&](const Cand& c) { return c.src == i && c.tgt == j; });
          if (dup) continue;
          Cand c{i, j, 0.0, true, std::nullopt};
          appearance.push_back(c);
          ++taken;
        }
      }
    }
    const std::size_t n_frustum = cands.size();
    cands.insert(cands.end(), appearance.begin(), appearance.end());
    std::vector<std::optional<PairResult>> results(cands.size());
    std::atomic<std::size_t> cnext{0}, cdone{0};
    auto loop_work = [&](bool main_thread) {
      for (;;) {
        const std::size_t k = cnext.fetch_add(1);
        if (k >= cands.size()) break;
        auto& c = cands[k];
        Eigen::Isometry3d init = poses[c.tgt].inverse() * poses[c.src];
        IcpAnchors anchors;
        if (c.appearance) {
          // Verified by features first: ICP starts from their fit, held by
          // its inliers.
          auto f = FitFeatures(views[c.src].features, views[c.tgt].features,
                               options.min_loop_feature_inliers);
          if (!f) {
            const std::size_t d = cdone.fetch_add(1) + 1;
            if (main_thread && d < cands.size()) report_progress("loops", d, cands.size());
            continue;
          }
          init = f->target_from_source;
          c.init = init;
          anchors.source = std::move(f->source_points);
          anchors.target = std::move(f->target_points);
        }
        auto r = RegisterPointToPlane(views[c.src].levels, views[c.tgt].levels, voxels, init,
                                      options.icp, anchors.source.empty() ? nullptr : &anchors);
        if (r.ok()) {
          r->quality.overlap =
              c.appearance
                  ? FrustumOverlap(views[c.src].levels.front(), r->target_from_source, intrinsics,
                                   options.preprocess.min_depth, options.preprocess.max_depth)
                  : c.overlap;
          results[k] = *r;
        }
        const std::size_t d = cdone.fetch_add(1) + 1;
        if (main_thread && d < cands.size()) report_progress("loops", d, cands.size());
      }
    };
    {
      std::vector<std::thread> pool;
      for (int w = 1; w < workers; ++w) pool.emplace_back(loop_work, false);
      loop_work(true);
      for (auto& t : pool) t.join();
      report_progress("loops", cands.size(), cands.size());
    }
    std::size_t loops = 0;
    for (std::size_t k = 0; k < cands.size(); ++k) {
      ImportPair pair{cands[k].src, cands[k].tgt, true, false, {}};
      if (results[k]) {
        pair.quality = results[k]->quality;
        const Eigen::Isometry3d init = poses[cands[k].tgt].inverse() * poses[cands[k].src];
        const Eigen::Isometry3d corr = init.inverse() * results[k]->target_from_source;
        double max_t = guess ? options.max_guess_correction * 2 : 0.3;
        double max_r = guess ? options.max_guess_correction_deg * 2 : 15.0;
        if (guess && options.loop_gate_sigmas > 0) {
          const std::size_t a = cands[k].tgt, b = cands[k].src;
          max_t = std::max(max_t,
                           options.loop_gate_sigmas * std::sqrt(chain_var_t[b] - chain_var_t[a]));
          max_r = std::max(
              max_r, options.loop_gate_sigmas * std::sqrt(chain_var_deg[b] - chain_var_deg[a]));
        }
        if (guess && k >= n_frustum && options.appearance_gate_sigmas > 0) {
          const std::size_t a = cands[k].tgt, b = cands[k].src;
          const double g = options.appearance_gate_sigmas;
          max_t = std::max(max_t, g * std::sqrt(chain_var_t[b] - chain_var_t[a]));
          max_r = std::max(max_r, g * std::sqrt(chain_var_deg[b] - chain_var_deg[a]));
        }
        // Without a pose guess an appearance loop is not held to the chain
        // (the chain may be what is wrong); the back end's cycle check is.
        const bool gated = !(k >= n_frustum && !guess);
        const bool within = !gated || (corr.translation().norm() < max_t && AngleDeg(corr) < max_r);
        // The ICP of an appearance loop must stay near its feature fit.
        bool near_fit = true;
        if (cands[k].init) {
          const Eigen::Isometry3d moved = cands[k].init->inverse() * results[k]->target_from_source;
          near_fit = moved.translation().norm() < 0.1 && AngleDeg(moved) < 5.0;
        }
        if (Trusted(pair.quality, options) && within && near_fit) {
          pair.accepted = true;
          PoseEdge e;
          e.i = cands[k].tgt;
          e.j = cands[k].src;
          e.i_from_j = results[k]->target_from_source;
          e.information = EdgeInformation(*results[k], views[cands[k].src].levels.back().size());
          e.loop = true;
          edges.push_back(e);
          ++loops;
        }
      }
      report.pairs.push_back(pair);
    }
    // Join components through their loops: re-pose the smaller one (the
    // later one when equal) so the loop holds, then let the pose graph settle
    // it. Any two may join, not only view 0's: a first view nothing registers
    // must not leave the rest detached.
    if (robust) {
      for (bool changed = true; changed;) {
        changed = false;
        for (const auto& e : edges) {
          if (!e.loop) continue;
          const std::size_t ci = find(e.i), cj = find(e.j);
          if (ci == cj) continue;
          const std::size_t si = component_size(ci), sj = component_size(cj);
          const bool move_j = sj < si || (sj == si && cj > ci);
          const std::size_t inner = move_j ? e.i : e.j, outer = move_j ? e.j : e.i;
          const Eigen::Isometry3d want =
              move_j ? poses[e.i] * e.i_from_j : poses[e.j] * e.i_from_j.inverse();
          const Eigen::Isometry3d fix = want * poses[outer].inverse();
          const std::size_t co = find(outer);
          for (std::size_t v = 0; v < n; ++v)
            if (find(v) == co) poses[v] = fix * poses[v];
          unite(inner, outer);
          has_icp_edge[inner] = has_icp_edge[outer] = 1;
          changed = true;
        }
      }
      for (const auto& e : edges)
        if (e.loop && find(e.i) == find(e.j)) has_icp_edge[e.i] = has_icp_edge[e.j] = 1;
    }
    if (loops > 0 || guess) {
      // The graph of the anchoring component alone, its first view the gauge
      // (views outside it stay out: their edges would only hold them to each
      // other), its indices mapped back after.
      const std::size_t anchor = anchor_root();
      std::vector<std::size_t> members, local(n, n);
      for (std::size_t v = 0; v < n; ++v) {
        if (robust && find(v) != anchor) continue;
        local[v] = members.size();
        members.push_back(v);
      }
      std::vector<PoseEdge> kept_edges;
      for (PoseEdge e : edges) {
        if (local[e.i] == n || local[e.j] == n) continue;
        e.i = local[e.i];
        e.j = local[e.j];
        kept_edges.push_back(e);
      }
      std::vector<Eigen::Isometry3d> sub;
      for (std::size_t v : members) sub.push_back(poses[v]);
      report_progress("pose graph", 0, 1);
      SOMKB_ASSIGN_OR_RETURN(report.pose_graph,
                             OptimisePoseGraph(sub, kept_edges, options.pose_graph));
      for (std::size_t k = 0; k < members.size(); ++k) poses[members[k]] = sub[k];
      for (PoseEdge& e : kept_edges) {
        e.i = members[e.i];
        e.j = members[e.j];
      }
      for (DroppedEdge& d : report.pose_graph.dropped) {
        d.i = members[d.i];
        d.j = members[d.j];
      }
      // Mark pruned loops as not accepted in the report.
      for (auto& p : report.pairs) {
        if (!p.loop || !p.accepted) continue;
        const bool kept = std::any_of(kept_edges.begin(), kept_edges.end(), [&](const PoseEdge& e) {
          return e.loop && e.i == p.target && e.j == p.source;
        });
        p.accepted = kept;
      }
      report_progress("pose graph", 1, 1);
    }
  }
  if (robust) {
    const std::size_t anchor = anchor_root();
    std::map<std::size_t, std::vector<std::size_t>> groups;
    for (std::size_t v = 0; v < n; ++v) {
      if (find(v) != anchor || (n > 1 && !has_icp_edge[v])) report.unregistered.push_back(v);
      if (find(v) != anchor && has_icp_edge[v]) groups[find(v)].push_back(v);
    }
    for (auto& [root, views_of] : groups)
      if (views_of.size() > 1) report.detached_groups.push_back(std::move(views_of));
  }
  report.poses = poses;

  // 4. Figures against the truth, when there is one.
  if (std::all_of(report.frames.begin(), report.frames.end(),
                  [](const FrameInfo& f) { return f.truth.has_value(); }) &&
      n >= 3) {
    std::vector<Eigen::Isometry3d> truth;
    for (const auto& f : report.frames) truth.push_back(*f.truth);
    auto ate = AbsoluteTrajectoryError(poses, truth);
    if (ate.ok()) report.ate_rmse = ate->rmse;
    if (std::all_of(report.frames.begin(), report.frames.end(),
                    [](const FrameInfo& f) { return f.pose_guess.has_value(); })) {
      std::vector<Eigen::Isometry3d> g;
      for (const auto& f : report.frames) g.push_back(*f.pose_guess);
      auto gate = AbsoluteTrajectoryError(g, truth);
      if (gate.ok()) report.guess_ate_rmse = gate->rmse;
    }
  }
  return Status::Ok();
}

}  // namespace

Status RegisterViews(const std::vector<ProcessedView>& views,
                     const CameraIntrinsics& intrinsics,
                     const ImportOptions& options,
                     ImportReport& report) {
  SOMKB_RETURN_IF_ERROR(ValidateOdometryModel(options));
  return RegisterViewsImpl(views, intrinsics, options, report, Clock::now());
}

namespace {

// Point i's x y z (and nx ny nz) as little-endian floats, as PLY and PCD store them.
void AppendXyzNormal(const PointSet& cloud, std::size_t i, bool normals, std::vector<char>& buf) {
  const char* p = reinterpret_cast<const char*>(cloud.points[i].data());
  buf.insert(buf.end(), p, p + 12);
  if (normals) {
    const char* n = reinterpret_cast<const char*>(cloud.normals[i].data());
    buf.insert(buf.end(), n, n + 12);
  }
}

}  // namespace

Status WritePly(const std::string& path, const PointSet& cloud) {
  std::ofstream out(path, std::ios::binary);
  if (!out) return IOError(path + ": cannot write; check the folder is writable");
  const bool normals = cloud.has_normals(), colors = cloud.has_colors();
  out << "ply\nformat binary_little_endian 1.0\ncomment somkb import\nelement vertex "
      << cloud.size() << "\nproperty float x\nproperty float y\nproperty float z\n";
  if (normals) out << "property float nx\nproperty float ny\nproperty float nz\n";
  if (colors) out << "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  out << "end_header\n";
  std::vector<char> buf;
  buf.reserve(cloud.size() * 27);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    AppendXyzNormal(cloud, i, normals, buf);
    if (colors) buf.insert(buf.end(), cloud.colors[i].begin(), cloud.colors[i].end());
  }
  out.write(buf.data(), static_cast<std::streamsize>(buf.size()));
  out.close();
  if (!out) return IOError(path + ": write failed (disk full?)");
  return Status::Ok();
}

Status WritePcd(const std::string& path, const PointSet& cloud) {
  std::ofstream out(path, std::ios::binary);
  if (!out) return IOError(path + ": cannot write; check the folder is writable");
  const bool normals = cloud.has_normals(), colors = cloud.has_colors();
  const int fields = 3 + (normals ? 3 : 0) + (colors ? 1 : 0);
  out << "# .PCD v0.7 - Point Cloud Data file format (somkb import)\nVERSION 0.7\nFIELDS x y z"
      << (normals ? " normal_x normal_y normal_z" : "") << (colors ? " rgb" : "") << "\nSIZE";
  for (int i = 0; i < fields; ++i) out << " 4";
  out << "\nTYPE";
  for (int i = 0; i < fields; ++i) out << " F";
  out << "\nCOUNT";
  for (int i = 0; i < fields; ++i) out << " 1";
  out << "\nWIDTH " << cloud.size() << "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS "
      << cloud.size() << "\nDATA binary\n";
  std::vector<char> buf;
  buf.reserve(cloud.size() * static_cast<std::size_t>(fields) * 4);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    AppendXyzNormal(cloud, i, normals, buf);
    if (colors) {
      const std::uint32_t rgb = (static_cast<std::uint32_t>(cloud.colors[i][0]) << 16) |
                                (static_cast<std::uint32_t>(cloud.colors[i][1]) << 8) |
                                cloud.colors[i][2];
      const char* c = reinterpret_cast<const char*>(&rgb);
      buf.insert(buf.end(), c, c + 4);
    }
  }
  out.write(buf.data(), static_cast<std::streamsize>(buf.size()));
  out.close();
  if (!out) return IOError(path + ": write failed (disk full?)");
  return Status::Ok();
}

Result<ImportReport> ImportCapture(const std::string& capture_dir, const ImportOptions& options) {
  const auto start = Clock::now();
  SOMKB_RETURN_IF_ERROR(options.preprocess.Validate());
  SOMKB_RETURN_IF_ERROR(ValidateOdometryModel(options));
  if (!(options.merge_voxel > 0)) return InvalidArgumentError("import: merge_voxel must be > 0 m");
  SOMKB_ASSIGN_OR_RETURN(Capture capture, Capture::Open(capture_dir, options.capture));
  if (!options.out_dir.empty()) {
    std::error_code ec;
    fs::create_directories(options.out_dir, ec);
    if (ec || !fs::is_directory(options.out_dir)) {
      return IOError(options.out_dir + ": cannot create the output folder (" + ec.message() +
                     "); choose a writable --out");
    }
  }
  auto report_progress = [&](const char* stage, std::size_t done, std::size_t total) {
    if (options.progress) options.progress({stage, done, total, Seconds(start)});
  };
  ImportReport report;
  report.capture_dir = capture.dir();
  report.kind = capture.kind();
  report.intrinsics = capture.intrinsics();
  report.intrinsics_source = capture.intrinsics_source();

  // 1. Preprocess, streamed: each worker holds one full-resolution view.
  const std::size_t n_all = capture.size();
  std::vector<std::optional<ProcessedView>> processed(n_all);
  std::vector<Status> errors(n_all);
  std::atomic<std::size_t> next{0}, done{0};
  PreprocessOptions pre = options.preprocess;
  const int workers = std::max(1, std::min<int>(pre.threads, static_cast<int>(n_all)));
  pre.threads = 1;
  auto work = [&](bool main_thread) {
    for (;;) {
      const std::size_t i = next.fetch_add(1);
      if (i >= n_all) break;
      auto view = capture.LoadView(i);
      if (!view.ok()) {
        errors[i] = view.status();
      } else {
        auto pv = Preprocess(*view, pre);
        if (pv.ok())
          processed[i] = std::move(*pv);
        else
          errors[i] = pv.status();
      }
      const std::size_t d = done.fetch_add(1) + 1;
      if (main_thread && d < n_all) report_progress("preprocess", d, n_all);
    }
  };
  {
    std::vector<std::thread> pool;
    for (int w = 1; w < workers; ++w) pool.emplace_back(work, false);
    work(true);
    for (auto& t : pool) t.join();
  }
  report_progress("preprocess", n_all, n_all);
  std::vector<ProcessedView> views;
  std::vector<std::size_t> kept;  // capture index of each view
  for (std::size_t i = 0; i < n_all; ++i) {
    if (errors[i].ok()) {
      views.push_back(std::move(*processed[i]));
      kept.push_back(i);
      continue;
    }
    if (!options.skip_bad) {
      return Status(errors[i].code(), errors[i].message() + " (view " + std::to_string(i + 1) +
                                          " of " + std::to_string(n_all) +
                                          "; nothing was written)");
    }
    report.skipped.push_back(errors[i].message());
  }
  processed.clear();
  if (views.empty())
    return FailedPreconditionError(capture_dir + ": no view could be read; nothing was written");
  for (const auto& v : views) report.raw_points += v.raw_points;
  SOMKB_RETURN_IF_ERROR(RegisterViewsImpl(views, capture.intrinsics(), options, report, start));
  const std::size_t n = views.size();
  const std::vector<Eigen::Isometry3d>& poses = report.poses;

  // 5. Merge: views moved into the world, voxelised in chunks so memory stays
  // bounded; a view nothing registered has no pose to be merged at.
  std::vector<char> registered(n, 1);
  for (std::size_t v : report.unregistered) registered[v] = 0;
  PointSet merged;
  for (std::size_t i = 0; i < n; ++i) {
    if (!registered[i]) {
      report_progress("merge", i + 1, n);
      continue;
    }
    const PointSet& f = views[i].fine;
    const Eigen::Matrix3f r = poses[i].linear().cast<float>();
    const Eigen::Vector3f t = poses[i].translation().cast<float>();
    const bool normals = f.has_normals(), colors = f.has_colors();
    for (std::size_t k = 0; k < f.size(); ++k) {
      merged.points.push_back(r * f.points[k] + t);
      if (normals) merged.normals.push_back(r * f.normals[k]);
      if (colors) merged.colors.push_back(f.colors[k]);
    }
    // Views differ in what they carry (PCD without colour): keep arrays aligned.
    if (merged.normals.size() != merged.points.size()) merged.normals.clear();
    if (merged.colors.size() != merged.points.size()) merged.colors.clear();
    if (merged.size() > 4000000) merged = VoxelDownsample(merged, options.merge_voxel);
    views[i].levels.clear();
    report_progress("merge", i + 1, n);
  }
  views.clear();
  merged = VoxelDownsample(merged, options.merge_voxel);
  report.merged_points = merged.size();

  // 5b. Interpretation at the registered poses (the views are read again:
  // it needs the organised depth images that preprocessing reduced).
  if (options.interpret) {
    std::vector<PosedView> posed;
    bool organised = true;
    for (std::size_t i = 0; i < n && organised; ++i) {
      if (!registered[i]) continue;
      SOMKB_ASSIGN_OR_RETURN(View v, capture.LoadView(kept[i]));
      organised = v.organised();
      if (organised) posed.push_back({std::move(v), capture.intrinsics(), poses[i]});
    }
    if (organised && !posed.empty()) {
      InterpretOptions io = options.interpretation;
      io.progress = [&](const std::string& stage, std::size_t d, std::size_t t) {
        report_progress(("interpret " + stage).c_str(), d, t);
      };
      const bool z_up = report.kind == CaptureKind::kSimulator || capture.has_pose_guess();
      // Else the first registered view's image up (view 0 may be unregistered).
      const std::size_t first = static_cast<std::size_t>(
          std::find(registered.begin(), registered.end(), 1) - registered.begin());
      const Eigen::Vector3d up =
          z_up ? Eigen::Vector3d::UnitZ()
               : (poses[first < n ? first : 0].linear() * -Eigen::Vector3d::UnitY()).eval();
      SOMKB_ASSIGN_OR_RETURN(report.map, Interpret(posed, up, io));
    }
  }

  // 5c. The map's mesh from the merged cloud and the views at their poses (mesh.h).
  if (options.mesh) {
    // Only registered views texture and carve: an unregistered view has no pose.
    std::vector<PosedImage> images;
    std::size_t wanted = 0;
    bool organised = true;
    for (std::size_t i = 0; i < n && organised; ++i) {
      report_progress("mesh views", i + 1, n);
      if (!registered[i]) continue;
      ++wanted;
      SOMKB_ASSIGN_OR_RETURN(View v, capture.LoadView(kept[i]));
      organised = v.organised();  // PCD folders without images: untextured, uncarved
      if (!organised) break;
      SOMKB_ASSIGN_OR_RETURN(PosedImage img, MakePosedImage(v, capture.intrinsics(), poses[i]));
      images.push_back(std::move(img));
    }
    if (!organised || images.size() != wanted) images.clear();
    SOMKB_ASSIGN_OR_RETURN(
        report.mesh, BuildMapMesh(merged, images, options.meshing,
                                  [&](const std::string& stage, std::size_t d, std::size_t t) {
                                    report_progress(("mesh " + stage).c_str(), d, t);
                                  }));
  }

  // 6. Write, only now that everything succeeded.
  if (!options.out_dir.empty()) {
    const fs::path out(options.out_dir);
    std::vector<std::string> mesh_files;
    if (report.mesh) {
      SOMKB_RETURN_IF_ERROR(WriteMapMesh(*report.mesh, options.out_dir));
      mesh_files = report.mesh->files.all();
    }
    std::vector<StampedPose> traj;
    for (std::size_t i = 0; i < n; ++i) traj.push_back({report.frames[i].timestamp, poses[i]});
    const std::string files[] = {(out / "trajectory.txt").string(), (out / "cloud.ply").string(),
                                 (out / "cloud.pcd").string(), (out / "import.json").string()};
    SOMKB_RETURN_IF_ERROR(WriteTumTrajectory(files[0], traj));
    SOMKB_RETURN_IF_ERROR(WritePly(files[1], merged));
    SOMKB_RETURN_IF_ERROR(WritePcd(files[2], merged));
    nlohmann::json j;
    j["capture"] = report.capture_dir;
    j["kind"] = CaptureKindName(report.kind);
    j["views"] = n;
    j["skipped"] = report.skipped;
    j["unregistered_views"] = report.unregistered;
    j["detached_groups"] = report.detached_groups;
    for (const DroppedEdge& d : report.pose_graph.dropped) {
      j["dropped_loops"].push_back({{"i", d.i},
                                    {"j", d.j},
                                    {"reason", d.reason},
                                    {"translation_error_m", d.translation_error},
                                    {"rotation_error_deg", d.rotation_error_deg}});
    }
    j["merged_points"] = report.merged_points;
    j["raw_points"] = report.raw_points;
    if (report.ate_rmse >= 0) j["ate_rmse_m"] = report.ate_rmse;
    if (report.guess_ate_rmse >= 0) j["pose_guess_ate_rmse_m"] = report.guess_ate_rmse;
    if (report.map) {
      const SemanticMap& m = *report.map;
      nlohmann::json in;
      std::map<std::string, int> planes;
      for (const MapPlane& p : m.planes) ++planes[PlaneClassName(p.klass)];
      in["planes"] = planes;
      std::map<std::string, int> fronts;
      for (const Front& f : m.fronts) ++fronts[FrontClassName(f.klass)];
      in["fronts"] = fronts;
      int specular = 0;
      for (const Handle3d& h : m.handles) specular += h.specular;
      in["handles"] = m.handles.size();
      in["specular_handles"] = specular;
      in["cabinets"] = m.cabinets.size();
      std::map<std::string, int> objects;
      for (const SurfaceObject& o : m.objects) ++objects[SurfaceObjectClassName(o.klass)];
      in["objects"] = objects;
      in["floor_found"] = m.floor_found;
      std::vector<double> room;
      for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) room.push_back(m.T_world_room.matrix()(r, c));
      in["T_world_room"] = room;  // row-major 4x4
      in["seconds"] = m.seconds;
      j["interpretation"] = in;
    }
    for (const auto& p : report.pairs) {
      j["pairs"].push_back({{"source", p.source},
                            {"target", p.target},
                            {"loop", p.loop},
                            {"accepted", p.accepted},
                            {"fitness", p.quality.fitness},
                            {"inlier_rmse_m", p.quality.inlier_rmse},
                            {"overlap", p.quality.overlap},
                            {"iterations", p.quality.iterations}});
    }
    if (report.mesh) {
      const MeshOutcome& m = *report.mesh;
      j["mesh"] = {{"glb", m.files.glb},
                   {"triangles", m.mesh.mesh.faces.size()},
                   {"poisson_triangles", m.surface.poisson_triangles},
                   {"textured", m.textured},
                   {"atlas", {m.mesh.atlas_width, m.mesh.atlas_height}},
                   {"atlas_fill", m.texture.fill},
                   {"texel_size_m", m.texture.texel_size},
                   {"bounds_min", {m.bounds.min().x(), m.bounds.min().y(), m.bounds.min().z()}},
                   {"bounds_max", {m.bounds.max().x(), m.bounds.max().y(), m.bounds.max().z()}},
                   {"seconds", m.seconds}};
    }
    std::ofstream js(files[3]);
    js << j.dump(1) << "\n";
    js.close();
    if (!js) return IOError(files[3] + ": write failed (disk full?)");
    report.written.assign(std::begin(files), std::end(files));
    report.written.insert(report.written.end(), mesh_files.begin(), mesh_files.end());
    report_progress("write", 1, 1);
  }
  report.seconds = Seconds(start);
  return report;
}

}  // namespace somkb::mapping
