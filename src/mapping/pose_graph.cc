// SPDX-License-Identifier: BSD-3-Clause
//
// Pose graph over views, solved by Gauss-Newton with Eigen's sparse LDLT.
// Nodes are world_from_view poses updated on the right (T <- T exp(d));
// edge errors are log(Z^-1 T_i^-1 T_j) as (rotation vector, translation),
// whose Jacobians are taken numerically (a handful of edges per view makes
// that cheap and keeps the code short and obviously right).
#include <Eigen/Geometry>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>
#include <optional>

#include "somkb/mapping/registration.h"

namespace somkb::mapping {
namespace {

using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;

Eigen::Isometry3d Exp(const Vec6& d) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  const double a = d.head<3>().norm();
  if (a > 1e-15) t.linear() = Eigen::AngleAxisd(a, d.head<3>() / a).toRotationMatrix();
  t.translation() = d.tail<3>();
  return t;
}

Vec6 Log(const Eigen::Isometry3d& t) {
  Vec6 v;
  const Eigen::AngleAxisd aa(t.linear());
  v.head<3>() = aa.angle() * aa.axis();
  v.tail<3>() = t.translation();
  return v;
}

Vec6 EdgeError(const PoseEdge& e, const Eigen::Isometry3d& ti, const Eigen::Isometry3d& tj) {
  return Log(e.i_from_j.inverse() * ti.inverse() * tj);
}

// How far an edge's error is beyond the prune thresholds (1 = at them).
double Excess(const Vec6& r, const PoseGraphOptions& o) {
  return std::max(r.tail<3>().norm() / o.prune_translation,
                  r.head<3>().norm() * 180.0 / M_PI / o.prune_rotation_deg);
}

// Robust weights of the edges at the given poses: 1 for non-loop edges and
// loops within the thresholds, 1/s^2 for a loop s times beyond them.
std::vector<double> Weights(const std::vector<Eigen::Isometry3d>& poses,
                            const std::vector<PoseEdge>& edges,
                            const PoseGraphOptions& o) {
  std::vector<double> w(edges.size(), 1.0);
  if (!o.robust_loops) return w;
  for (std::size_t k = 0; k < edges.size(); ++k) {
    if (!edges[k].loop) continue;
    const double s = Excess(EdgeError(edges[k], poses[edges[k].i], poses[edges[k].j]), o);
    if (s > 1.0) w[k] = 1.0 / (s * s);
  }
  return w;
}

double TotalCost(const std::vector<Eigen::Isometry3d>& poses,
                 const std::vector<PoseEdge>& edges,
                 const std::vector<double>& w) {
  double c = 0;
  for (std::size_t k = 0; k < edges.size(); ++k) {
    const PoseEdge& e = edges[k];
    const Vec6 r = EdgeError(e, poses[e.i], poses[e.j]);
    c += w[k] * r.dot(e.information * r);
  }
  return c;
}

// The composition of non-loop edges along the shortest path from view a to
// view b (breadth first) with the path's length and the variances its edges'
// information gives (translation m^2, rotation rad^2, summed); nullopt when
// no chain connects them.
struct Chain {
  Eigen::Isometry3d a_from_b = Eigen::Isometry3d::Identity();
  std::size_t steps = 0;
  double var_t = 0.0, var_r = 0.0;
};
std::optional<Chain> ChainBetween(std::size_t a,
                                  std::size_t b,
                                  const std::vector<PoseEdge>& edges,
                                  std::size_t n) {
  struct Arc {
    std::size_t to;
    Eigen::Isometry3d from_to;
    double var_t, var_r;
  };
  std::vector<std::vector<Arc>> adj(n);
  for (const auto& e : edges) {
    if (e.loop) continue;
    const Mat6 cov = e.information.inverse();
    const double vr = cov.topLeftCorner<3, 3>().trace() / 3.0;
    const double vt = cov.bottomRightCorner<3, 3>().trace() / 3.0;
    if (!std::isfinite(vr) || !std::isfinite(vt)) continue;
    adj[e.i].push_back({e.j, e.i_from_j, vt, vr});
    adj[e.j].push_back({e.i, e.i_from_j.inverse(), vt, vr});
  }
  std::vector<std::optional<Chain>> at(n);
  at[a] = Chain{};
  std::vector<std::size_t> queue = {a};
  for (std::size_t q = 0; q < queue.size() && !at[b]; ++q) {
    const std::size_t v = queue[q];
    for (const Arc& arc : adj[v]) {
      if (at[arc.to]) continue;
      Chain c = *at[v];
      c.a_from_b = c.a_from_b * arc.from_to;
      ++c.steps;
      c.var_t += arc.var_t;
      c.var_r += arc.var_r;
      at[arc.to] = c;
      queue.push_back(arc.to);
    }
  }
  return at[b];
}

// Gauss-Newton to convergence; returns iterations used.
// Each iteration re-weighs the loops at the current poses (iteratively
// reweighted least squares) and keeps a step only when it lowers that cost.
int Solve(std::vector<Eigen::Isometry3d>& poses,
          const std::vector<PoseEdge>& edges,
          const PoseGraphOptions& options,
          double& cost) {
  const std::size_t n = poses.size();
  const Eigen::Index dim = static_cast<Eigen::Index>(6 * (n - 1));
  std::vector<double> w = Weights(poses, edges, options);
  cost = TotalCost(poses, edges, w);
  int it = 0;
  for (; it < options.max_iterations; ++it) {
    w = Weights(poses, edges, options);
    cost = TotalCost(poses, edges, w);
    std::vector<Eigen::Triplet<double>> trip;
    Eigen::VectorXd b = Eigen::VectorXd::Zero(dim);
    for (std::size_t k_edge = 0; k_edge < edges.size(); ++k_edge) {
      const PoseEdge& e = edges[k_edge];
      const Mat6 info = w[k_edge] * e.information;
      const Vec6 r = EdgeError(e, poses[e.i], poses[e.j]);
      Eigen::Matrix<double, 6, 12> j;
      const double h = 1e-7;
      for (int k = 0; k < 6; ++k) {
        Vec6 d = Vec6::Zero();
        d[k] = h;
        j.col(k) = (EdgeError(e, poses[e.i] * Exp(d), poses[e.j]) -
                    EdgeError(e, poses[e.i] * Exp(-d), poses[e.j])) /
                   (2 * h);
        j.col(6 + k) = (EdgeError(e, poses[e.i], poses[e.j] * Exp(d)) -
                        EdgeError(e, poses[e.i], poses[e.j] * Exp(-d))) /
                       (2 * h);
      }
      const Eigen::Matrix<double, 12, 12> hh = j.transpose() * info * j;
      const Eigen::Matrix<double, 12, 1> g = j.transpose() * info * r;
      const std::size_t nodes[2] = {e.i, e.j};
      for (int a = 0; a < 2; ++a) {
        if (nodes[a] == 0) continue;  // node 0 is the gauge: fixed
        const Eigen::Index ra = static_cast<Eigen::Index>(6 * (nodes[a] - 1));
        b.segment<6>(ra) -= g.segment<6>(6 * a);
        for (int c = 0; c < 2; ++c) {
          if (nodes[c] == 0) continue;
          const Eigen::Index rc = static_cast<Eigen::Index>(6 * (nodes[c] - 1));
          for (int x = 0; x < 6; ++x)
            for (int y = 0; y < 6; ++y) trip.emplace_back(ra + x, rc + y, hh(6 * a + x, 6 * c + y));
        }
      }
    }
    for (Eigen::Index d = 0; d < dim; ++d)
      trip.emplace_back(d, d, 1e-6);  // keeps unconstrained nodes solvable
    Eigen::SparseMatrix<double> hm(dim, dim);
    hm.setFromTriplets(trip.begin(), trip.end());
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(hm);
    if (ldlt.info() != Eigen::Success) break;
    const Eigen::VectorXd dx = ldlt.solve(b);
    if (!dx.allFinite()) break;
    std::vector<Eigen::Isometry3d> next = poses;
    for (std::size_t k = 1; k < n; ++k)
      next[k] = poses[k] * Exp(dx.segment<6>(static_cast<Eigen::Index>(6 * (k - 1))));
    const double c = TotalCost(next, edges, w);
    if (!(c <= cost)) break;
    poses = std::move(next);
    const double rel = (cost - c) / std::max(cost, 1e-30);
    cost = c;
    if (dx.lpNorm<Eigen::Infinity>() < 1e-9 || rel < 1e-10) {
      ++it;
      break;
    }
  }
  return it;
}

}  // namespace

Result<PoseGraphSummary> OptimisePoseGraph(std::vector<Eigen::Isometry3d>& poses,
                                           std::vector<PoseEdge>& edges,
                                           const PoseGraphOptions& options) {
  for (const auto& e : edges) {
    if (e.i >= poses.size() || e.j >= poses.size() || e.i == e.j) {
      return InvalidArgumentError("pose graph: edge " + std::to_string(e.i) + "-" +
                                  std::to_string(e.j) + " names a missing view");
    }
    if (!e.information.allFinite())
      return InvalidArgumentError("pose graph: an edge has a non-finite information matrix");
  }
  PoseGraphSummary s;
  if (poses.size() < 2 || edges.empty()) return s;
  s.initial_cost = TotalCost(poses, edges, std::vector<double>(edges.size(), 1.0));
  auto drop = [&](std::size_t k, const char* reason, const Vec6& r) {
    s.dropped.push_back(
        {edges[k].i, edges[k].j, reason, r.tail<3>().norm(), r.head<3>().norm() * 180.0 / M_PI});
    edges.erase(edges.begin() + static_cast<std::ptrdiff_t>(k));
  };
  // Cycle check: each loop against the chain of non-loop edges it closes.
  if (options.cycle_check) {
    for (std::size_t k = edges.size(); k-- > 0;) {
      if (!edges[k].loop) continue;
      const auto chain = ChainBetween(edges[k].i, edges[k].j, edges, poses.size());
      if (!chain) continue;  // the loop joins parts no chain joins: nothing to check against
      const Vec6 r = Log(edges[k].i_from_j.inverse() * chain->a_from_b);
      const double st = static_cast<double>(chain->steps);
      // Three sigmas of what the chain's own edges say they may be off, a
      // rotation's error acting over the chain's reach, on top of the drift.
      const double reach = chain->a_from_b.translation().norm() + 0.5;
      const double tol_t = options.cycle_translation + options.cycle_translation_per_view * st +
                           3.0 * std::sqrt(chain->var_t) + 3.0 * std::sqrt(chain->var_r) * reach;
      const double tol_r_deg = options.cycle_rotation_deg +
                               options.cycle_rotation_deg_per_view * st +
                               3.0 * std::sqrt(chain->var_r) * 180.0 / M_PI;
      if (r.tail<3>().norm() > tol_t || r.head<3>().norm() * 180.0 / M_PI > tol_r_deg) {
        drop(k, "cycle", r);
      }
    }
  }
  const std::vector<Eigen::Isometry3d> start = poses;
  for (;;) {
    poses = start;
    double cost = 0;
    s.iterations += Solve(poses, edges, options, cost);
    s.final_cost = cost;
    // Prune the worst inconsistent loop edge, then solve again from the start.
    double worst = 1.0;
    std::size_t worst_k = edges.size();
    for (std::size_t k = 0; k < edges.size(); ++k) {
      if (!edges[k].loop) continue;
      const double score =
          Excess(EdgeError(edges[k], poses[edges[k].i], poses[edges[k].j]), options);
      if (score > worst) {
        worst = score;
        worst_k = k;
      }
    }
    if (worst_k == edges.size() || s.dropped.size() >= 100) break;
    drop(worst_k, "residual",
         EdgeError(edges[worst_k], poses[edges[worst_k].i], poses[edges[worst_k].j]));
  }
  s.pruned_edges = static_cast<int>(s.dropped.size());
  // The reported cost is the plain (unweighted) one of the kept edges.
  s.final_cost = TotalCost(poses, edges, std::vector<double>(edges.size(), 1.0));
  return s;
}

Result<TrajectoryError> AbsoluteTrajectoryError(const std::vector<Eigen::Isometry3d>& estimate,
                                                const std::vector<Eigen::Isometry3d>& truth) {
  if (estimate.size() != truth.size()) {
    return InvalidArgumentError("ATE: estimate has " + std::to_string(estimate.size()) +
                                " poses, truth " + std::to_string(truth.size()));
  }
  if (estimate.size() < 3) return InvalidArgumentError("ATE: needs at least 3 poses");
  const Eigen::Index n = static_cast<Eigen::Index>(estimate.size());
  Eigen::Matrix3Xd a(3, n), b(3, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    a.col(i) = estimate[static_cast<std::size_t>(i)].translation();
    b.col(i) = truth[static_cast<std::size_t>(i)].translation();
  }
  const Eigen::Matrix4d align = Eigen::umeyama(a, b, false);
  std::vector<double> err(static_cast<std::size_t>(n));
  double sum2 = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector3d p = align.topLeftCorner<3, 3>() * a.col(i) + align.topRightCorner<3, 1>();
    err[static_cast<std::size_t>(i)] = (p - b.col(i)).norm();
    sum2 += err[static_cast<std::size_t>(i)] * err[static_cast<std::size_t>(i)];
  }
  TrajectoryError out;
  out.pairs = estimate.size();
  out.rmse = std::sqrt(sum2 / static_cast<double>(n));
  out.max = *std::max_element(err.begin(), err.end());
  std::nth_element(err.begin(), err.begin() + n / 2, err.end());
  out.median = err[static_cast<std::size_t>(n / 2)];
  return out;
}

}  // namespace somkb::mapping
