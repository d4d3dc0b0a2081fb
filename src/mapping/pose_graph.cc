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

double TotalCost(const std::vector<Eigen::Isometry3d>& poses, const std::vector<PoseEdge>& edges) {
  double c = 0;
  for (const auto& e : edges) {
    const Vec6 r = EdgeError(e, poses[e.i], poses[e.j]);
    c += r.dot(e.information * r);
  }
  return c;
}

// Gauss-Newton to convergence; returns iterations used.
int Solve(std::vector<Eigen::Isometry3d>& poses,
          const std::vector<PoseEdge>& edges,
          int max_iterations,
          double& cost) {
  const std::size_t n = poses.size();
  const Eigen::Index dim = static_cast<Eigen::Index>(6 * (n - 1));
  cost = TotalCost(poses, edges);
  int it = 0;
  for (; it < max_iterations; ++it) {
    std::vector<Eigen::Triplet<double>> trip;
    Eigen::VectorXd b = Eigen::VectorXd::Zero(dim);
    for (const auto& e : edges) {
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
      const Eigen::Matrix<double, 12, 12> hh = j.transpose() * e.information * j;
      const Eigen::Matrix<double, 12, 1> g = j.transpose() * e.information * r;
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
    const double c = TotalCost(next, edges);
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
  s.initial_cost = TotalCost(poses, edges);
  const std::vector<Eigen::Isometry3d> start = poses;
  for (;;) {
    poses = start;
    double cost = 0;
    s.iterations += Solve(poses, edges, options.max_iterations, cost);
    s.final_cost = cost;
    // Prune the worst inconsistent loop edge, then solve again from the start.
    double worst = 1.0;
    std::size_t worst_k = edges.size();
    for (std::size_t k = 0; k < edges.size(); ++k) {
      if (!edges[k].loop) continue;
      const Vec6 r = EdgeError(edges[k], poses[edges[k].i], poses[edges[k].j]);
      const double score = std::max(r.tail<3>().norm() / options.prune_translation,
                                    r.head<3>().norm() * 180.0 / M_PI / options.prune_rotation_deg);
      if (score > worst) {
        worst = score;
        worst_k = k;
      }
    }
    if (worst_k == edges.size() || s.pruned_edges >= 100) break;
    edges.erase(edges.begin() + static_cast<std::ptrdiff_t>(worst_k));
    ++s.pruned_edges;
  }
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
