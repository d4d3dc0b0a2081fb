// SPDX-License-Identifier: BSD-3-Clause
//
// Point-to-plane ICP minimised by Levenberg-Marquardt, coarse to fine.
//
// Nearest-neighbour search dominates ICP (see ../shared/reference/
// pcl-anchors.md: PCL's per-query KdTreeFLANN calls cost ~2.7 us each, mostly
// OpenMP set-up). Here every iteration asks FLANN's single kd-tree for all
// source points in one batched call, split over our own threads. Rejection:
// distance (shrinking with the level), normal compatibility and a Huber
// weight on the point-to-plane residual.
#include <flann/algorithms/dist.h>
#include <flann/algorithms/kdtree_single_index.h>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <thread>

#include "somkb/mapping/registration.h"

namespace somkb::mapping {
namespace {

using Tree = flann::KDTreeSingleIndex<flann::L2_Simple<float>>;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;

// A kd-tree over a point set, queried in batches.
class NearestNeighbours {
 public:
  explicit NearestNeighbours(const std::vector<Eigen::Vector3f>& points)
      : data_(const_cast<float*>(points.front().data()), points.size(), 3, sizeof(Eigen::Vector3f)),
        tree_(data_, flann::KDTreeSingleIndexParams(12, false)) {
    tree_.buildIndex();
  }
  // For each query: index of its nearest point and the squared distance.
  void Query(const std::vector<Eigen::Vector3f>& queries,
             std::vector<std::size_t>& index,
             std::vector<float>& dist2,
             int threads) const {
    const std::size_t n = queries.size();
    index.assign(n, 0);
    dist2.assign(n, 0.f);
    if (n == 0) return;
    auto run = [&](std::size_t begin, std::size_t end) {
      if (begin >= end) return;
      flann::Matrix<float> q(const_cast<float*>(queries[begin].data()), end - begin, 3,
                             sizeof(Eigen::Vector3f));
      flann::Matrix<std::size_t> idx(index.data() + begin, end - begin, 1);
      flann::Matrix<float> d(dist2.data() + begin, end - begin, 1);
      flann::SearchParams params(-1, 0.0f, false);
      tree_.knnSearch(q, idx, d, 1, params);
    };
    if (threads <= 1 || n < 4096) {
      run(0, n);
      return;
    }
    std::vector<std::thread> pool;
    const std::size_t chunk =
        (n + static_cast<std::size_t>(threads) - 1) / static_cast<std::size_t>(threads);
    for (int t = 1; t < threads; ++t) {
      pool.emplace_back(run, std::min(n, chunk * static_cast<std::size_t>(t)),
                        std::min(n, chunk * static_cast<std::size_t>(t + 1)));
    }
    run(0, std::min(n, chunk));
    for (auto& th : pool) th.join();
  }

 private:
  flann::Matrix<float> data_;
  mutable Tree tree_;
};

Eigen::Isometry3d ExpUpdate(const Vec6& delta) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  const Eigen::Vector3d w = delta.head<3>();
  const double angle = w.norm();
  if (angle > 1e-12) t.linear() = Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
  t.translation() = delta.tail<3>();
  return t;
}

struct Correspondence {
  Eigen::Vector3d p;  // source point (source frame)
  Eigen::Vector3d q;  // target point
  Eigen::Vector3d n;  // target normal
};

double HuberWeight(double r, double k) {
  const double a = std::abs(r);
  return a <= k ? 1.0 : k / a;
}

// Point-to-point anchor terms: weight per anchor and Huber threshold (m).
struct AnchorTerms {
  const IcpAnchors* a = nullptr;
  double weight = 0.0;
  double huber = 0.0;
};

double Cost(const std::vector<Correspondence>& c,
            const Eigen::Isometry3d& t,
            double k,
            const AnchorTerms& an = {}) {
  double cost = 0;
  for (const auto& e : c) {
    const double r = e.n.dot(t * e.p - e.q);
    const double a = std::abs(r);
    cost += a <= k ? 0.5 * r * r : k * (a - 0.5 * k);
  }
  if (an.a) {
    for (std::size_t i = 0; i < an.a->source.size(); ++i) {
      const double a = (t * an.a->source[i] - an.a->target[i]).norm();
      cost += an.weight * (a <= an.huber ? 0.5 * a * a : an.huber * (a - 0.5 * an.huber));
    }
  }
  return cost;
}

// Gauss-Newton system of the point-to-plane residuals at t (left update).
void Linearise(const std::vector<Correspondence>& c,
               const Eigen::Isometry3d& t,
               double k,
               Mat6& h,
               Vec6& g,
               bool weighted,
               const AnchorTerms& an = {}) {
  h.setZero();
  g.setZero();
  if (an.a) {
    for (std::size_t i = 0; i < an.a->source.size(); ++i) {
      const Eigen::Vector3d pt = t * an.a->source[i];
      const Eigen::Vector3d r = pt - an.a->target[i];
      const double a = r.norm();
      const double w = an.weight * (a <= an.huber ? 1.0 : an.huber / a);
      // Rows e_k: d(e_k . (w x pt))/dw = pt x e_k; skew(pt) holds them as columns.
      Eigen::Matrix<double, 3, 6> j;
      j.leftCols<3>() << 0, pt.z(), -pt.y(), -pt.z(), 0, pt.x(), pt.y(), -pt.x(), 0;
      j.rightCols<3>().setIdentity();
      h.noalias() += w * j.transpose() * j;
      g.noalias() += w * j.transpose() * r;
    }
  }
  for (const auto& e : c) {
    const Eigen::Vector3d pt = t * e.p;
    const double r = e.n.dot(pt - e.q);
    Vec6 j;
    j.head<3>() = pt.cross(e.n);
    j.tail<3>() = e.n;
    const double w = weighted ? HuberWeight(r, k) : 1.0;
    h.noalias() += w * j * j.transpose();
    g.noalias() += w * r * j;
  }
}

}  // namespace

Result<PairResult> RegisterPointToPlane(const std::vector<PointSet>& source_levels,
                                        const std::vector<PointSet>& target_levels,
                                        const std::vector<double>& level_voxels,
                                        const Eigen::Isometry3d& initial_guess,
                                        const IcpOptions& options,
                                        const IcpAnchors* anchors) {
  if (source_levels.empty() || source_levels.size() != target_levels.size() ||
      level_voxels.size() != source_levels.size()) {
    return InvalidArgumentError(
        "ICP: source, target and voxel levels must have the same non-zero count");
  }
  if (options.max_iterations < 1) return InvalidArgumentError("ICP: max_iterations must be >= 1");
  for (std::size_t l = 0; l < target_levels.size(); ++l) {
    if (target_levels[l].size() < 6 || source_levels[l].size() < 6) {
      return FailedPreconditionError(
          "ICP: a level has fewer than 6 points; the views are nearly empty");
    }
    if (!target_levels[l].has_normals())
      return InvalidArgumentError("ICP: target levels need normals");
  }
  PairResult result;
  Eigen::Isometry3d t = initial_guess;
  const double cos_max = std::cos(options.max_normal_angle_deg * M_PI / 180.0);
  std::vector<Eigen::Vector3f> moved;
  std::vector<std::size_t> nn;
  std::vector<float> d2;
  std::vector<Correspondence> corr;
  double last_max_dist = 0;
  for (std::size_t l = 0; l < source_levels.size(); ++l) {
    const PointSet& src = source_levels[l];
    const PointSet& tgt = target_levels[l];
    const double max_dist = std::max(options.min_correspondence_distance,
                                     options.max_correspondence_factor * level_voxels[l]);
    last_max_dist = max_dist;
    const double huber = std::max(1e-4, options.huber_factor * level_voxels[l]);
    NearestNeighbours tree(tgt.points);
    moved.resize(src.size());
    bool converged = false;
    for (int it = 0; it < options.max_iterations; ++it) {
      ++result.quality.iterations;
      const Eigen::Matrix3f rf = t.linear().cast<float>();
      const Eigen::Vector3f tf = t.translation().cast<float>();
      for (std::size_t i = 0; i < src.size(); ++i) moved[i] = rf * src.points[i] + tf;
      tree.Query(moved, nn, d2, options.threads);
      corr.clear();
      const float max_d2 = static_cast<float>(max_dist * max_dist);
      for (std::size_t i = 0; i < src.size(); ++i) {
        if (d2[i] > max_d2) continue;
        const Eigen::Vector3f& n = tgt.normals[nn[i]];
        if (src.has_normals() && (rf * src.normals[i]).dot(n) < cos_max) continue;
        corr.push_back(
            {src.points[i].cast<double>(), tgt.points[nn[i]].cast<double>(), n.cast<double>()});
      }
      if (corr.size() < 6) {
        return FailedPreconditionError("ICP: fewer than 6 correspondences within " +
                                       std::to_string(max_dist) +
                                       " m; the views do not overlap from this initial guess");
      }
      AnchorTerms an;
      if (anchors && !anchors->source.empty() && anchors->source.size() == anchors->target.size()) {
        const double s = std::max(1e-3, anchors->sigma);
        an = {anchors, static_cast<double>(corr.size()) / 100.0 * (0.005 * 0.005) / (s * s),
              2.0 * s};
      }
      // Levenberg-Marquardt on this correspondence set.
      double lambda = 1e-4;
      double cost = Cost(corr, t, huber, an);
      Eigen::Isometry3d start = t;
      for (int lm = 0; lm < 5; ++lm) {
        Mat6 h;
        Vec6 g;
        Linearise(corr, t, huber, h, g, true, an);
        bool improved = false;
        for (int tries = 0; tries < 6; ++tries) {
          Mat6 a = h;
          a.diagonal() += lambda * h.diagonal().cwiseMax(1e-9);
          const Vec6 delta = -a.ldlt().solve(g);
          if (!delta.allFinite()) break;
          const Eigen::Isometry3d cand = ExpUpdate(delta) * t;
          const double c = Cost(corr, cand, huber, an);
          if (c < cost) {
            t = cand;
            cost = c;
            lambda = std::max(1e-7, lambda * 0.1);
            improved = true;
            if (delta.head<3>().norm() < options.rotation_epsilon * 0.1 &&
                delta.tail<3>().norm() < options.translation_epsilon * 0.1) {
              lm = 5;
            }
            break;
          }
          lambda *= 10;
        }
        if (!improved) break;
      }
      const Eigen::Isometry3d step = t * start.inverse();
      const double dr = Eigen::AngleAxisd(step.linear()).angle();
      const double dt = step.translation().norm();
      if (dr < options.rotation_epsilon && dt < options.translation_epsilon) {
        converged = true;
        break;
      }
    }
    if (l + 1 == source_levels.size()) result.quality.converged = converged;
  }
  // Quality and information at the finest level with the final transform.
  {
    const PointSet& src = source_levels.back();
    const PointSet& tgt = target_levels.back();
    NearestNeighbours tree(tgt.points);
    const Eigen::Matrix3f rf = t.linear().cast<float>();
    const Eigen::Vector3f tf = t.translation().cast<float>();
    moved.resize(src.size());
    for (std::size_t i = 0; i < src.size(); ++i) moved[i] = rf * src.points[i] + tf;
    tree.Query(moved, nn, d2, options.threads);
    const float max_d2 = static_cast<float>(last_max_dist * last_max_dist);
    std::size_t inliers = 0;
    double sum2 = 0;
    Mat6 info = Mat6::Zero();
    for (std::size_t i = 0; i < src.size(); ++i) {
      if (d2[i] > max_d2) continue;
      ++inliers;
      sum2 += d2[i];
      const Eigen::Vector3d n = tgt.normals[nn[i]].cast<double>();
      const Eigen::Vector3d pt = moved[i].cast<double>();
      Vec6 j;
      j.head<3>() = pt.cross(n);
      j.tail<3>() = n;
      info.noalias() += j * j.transpose();
    }
    result.quality.fitness = static_cast<double>(inliers) / static_cast<double>(src.size());
    result.quality.inlier_rmse = inliers ? std::sqrt(sum2 / static_cast<double>(inliers)) : 0.0;
    result.information = info;
  }
  result.target_from_source = t;
  return result;
}

double FrustumOverlap(const PointSet& source,
                      const Eigen::Isometry3d& target_from_source,
                      const CameraIntrinsics& k,
                      double min_depth,
                      double max_depth) {
  if (source.size() == 0) return 0.0;
  const std::size_t step = std::max<std::size_t>(1, source.size() / 2000);
  std::size_t inside = 0, total = 0;
  for (std::size_t i = 0; i < source.size(); i += step) {
    ++total;
    const Eigen::Vector3d p = target_from_source * source.points[i].cast<double>();
    if (p.z() < min_depth || p.z() > max_depth) continue;
    const double u = k.fx * p.x() / p.z() + k.cx;
    const double v = k.fy * p.y() / p.z() + k.cy;
    if (u >= 0 && v >= 0 && u < k.width && v < k.height) ++inside;
  }
  return static_cast<double>(inside) / static_cast<double>(total);
}

}  // namespace somkb::mapping
