// SPDX-License-Identifier: BSD-3-Clause
//
// Visual features for handheld captures without a pose guess: ORB keypoints
// (OpenCV) lifted to 3-D with the registered depth, matched by Hamming
// distance with Lowe's ratio test and a mutual check, and a rigid motion from
// 3-point RANSAC refined by Kabsch/Umeyama on the inliers.
#include <Eigen/Geometry>
#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstring>
#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "somkb/mapping/preprocess.h"
#include "somkb/mapping/registration.h"

namespace somkb::mapping {

ViewFeatures ExtractFeatures(const View& view, int max_features) {
  ViewFeatures out;
  if (view.gray.empty() || !view.organised()) return out;
  cv::Mat gray(view.height, view.width, CV_8UC1, const_cast<std::uint8_t*>(view.gray.data()));
  // ORB's 31-pixel patches leave little of a small image (QQVGA Kinect
  // clouds): detect on an upsampled copy instead.
  double scale = 1.0;
  cv::Mat image = gray;
  if (view.width < 320) {
    scale = std::ceil(320.0 / view.width);
    cv::resize(gray, image, cv::Size(), scale, scale, cv::INTER_LINEAR);
  }
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;
  try {
    auto orb = cv::ORB::create(max_features);
    orb->detectAndCompute(image, cv::noArray(), keypoints, descriptors);
  } catch (const cv::Exception&) {
    return out;
  }
  for (std::size_t i = 0; i < keypoints.size(); ++i) {
    const int c = static_cast<int>(std::lround(keypoints[i].pt.x / scale));
    const int r = static_cast<int>(std::lround(keypoints[i].pt.y / scale));
    if (c < 0 || r < 0 || c >= view.width || r >= view.height) continue;
    const Eigen::Vector3f& p = view.points[static_cast<std::size_t>(r) * view.width + c];
    if (!p.allFinite()) continue;
    std::array<std::uint8_t, 32> d{};
    std::memcpy(d.data(), descriptors.ptr<std::uint8_t>(static_cast<int>(i)), 32);
    out.points.push_back(p);
    out.descriptors.push_back(d);
  }
  return out;
}

namespace {

int Hamming(const std::array<std::uint8_t, 32>& a, const std::array<std::uint8_t, 32>& b) {
  int d = 0;
  for (int i = 0; i < 32; i += 8) {
    std::uint64_t x, y;
    std::memcpy(&x, a.data() + i, 8);
    std::memcpy(&y, b.data() + i, 8);
    d += std::popcount(x ^ y);
  }
  return d;
}

// Best and second-best match of each of the first `limit` descriptors of
// `from` among the first `limit` of `to`.
std::vector<int> BestMatches(const ViewFeatures& from,
                             const ViewFeatures& to,
                             double ratio,
                             std::size_t limit = SIZE_MAX) {
  const std::size_t nf = std::min(limit, from.descriptors.size());
  const std::size_t nt = std::min(limit, to.descriptors.size());
  std::vector<int> best(nf, -1);
  for (std::size_t i = 0; i < nf; ++i) {
    int d1 = 1 << 30, d2 = 1 << 30, j1 = -1;
    for (std::size_t j = 0; j < nt; ++j) {
      const int d = Hamming(from.descriptors[i], to.descriptors[j]);
      if (d < d1) {
        d2 = d1;
        d1 = d;
        j1 = static_cast<int>(j);
      } else if (d < d2)
        d2 = d;
    }
    if (j1 >= 0 && d1 < 64 && d1 < ratio * d2) best[i] = j1;
  }
  return best;
}

Eigen::Isometry3d Kabsch(const Eigen::Matrix3Xd& src, const Eigen::Matrix3Xd& dst) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.matrix() = Eigen::umeyama(src, dst, false);
  return t;
}

// Pairs (i in from, j in to) that pick each other.
std::vector<std::pair<int, int>> MutualMatches(const ViewFeatures& a,
                                               const ViewFeatures& b,
                                               std::size_t limit) {
  const auto fwd = BestMatches(a, b, 0.8, limit);
  const auto bwd = BestMatches(b, a, 0.8, limit);
  std::vector<std::pair<int, int>> matches;
  for (std::size_t i = 0; i < fwd.size(); ++i) {
    if (fwd[i] >= 0 && bwd[static_cast<std::size_t>(fwd[i])] == static_cast<int>(i))
      matches.emplace_back(static_cast<int>(i), fwd[i]);
  }
  return matches;
}

}  // namespace

int AppearanceMatches(const ViewFeatures& a, const ViewFeatures& b, std::size_t max_features) {
  return static_cast<int>(MutualMatches(a, b, max_features).size());
}

std::optional<Eigen::Isometry3d> FeatureGuess(const ViewFeatures& source,
                                              const ViewFeatures& target,
                                              int min_inliers,
                                              double inlier_distance) {
  auto f = FitFeatures(source, target, min_inliers, inlier_distance);
  if (!f) return std::nullopt;
  return f->target_from_source;
}

std::optional<FeatureFit> FitFeatures(const ViewFeatures& source,
                                      const ViewFeatures& target,
                                      int min_inliers,
                                      double inlier_distance) {
  if (source.points.size() < 3 || target.points.size() < 3) return std::nullopt;
  const std::vector<std::pair<int, int>> matches = MutualMatches(source, target, SIZE_MAX);
  if (matches.size() < static_cast<std::size_t>(std::max(3, min_inliers))) return std::nullopt;
  const std::size_t m = matches.size();
  Eigen::Matrix3Xd src(3, m), dst(3, m);
  for (std::size_t k = 0; k < m; ++k) {
    src.col(static_cast<Eigen::Index>(k)) =
        source.points[static_cast<std::size_t>(matches[k].first)].cast<double>();
    dst.col(static_cast<Eigen::Index>(k)) =
        target.points[static_cast<std::size_t>(matches[k].second)].cast<double>();
  }
  std::mt19937 rng(12345);  // fixed: imports are reproducible
  std::uniform_int_distribution<std::size_t> pick(0, m - 1);
  const double d2 = inlier_distance * inlier_distance;
  std::vector<std::size_t> best_inliers;
  for (int it = 0; it < 500; ++it) {
    std::size_t a = pick(rng), b = pick(rng), c = pick(rng);
    if (a == b || b == c || a == c) continue;
    Eigen::Matrix3d s, d;
    s << src.col(static_cast<Eigen::Index>(a)), src.col(static_cast<Eigen::Index>(b)),
        src.col(static_cast<Eigen::Index>(c));
    d << dst.col(static_cast<Eigen::Index>(a)), dst.col(static_cast<Eigen::Index>(b)),
        dst.col(static_cast<Eigen::Index>(c));
    // Degenerate (nearly collinear) samples give no rotation.
    if ((s.col(1) - s.col(0)).cross(s.col(2) - s.col(0)).norm() < 1e-4) continue;
    const Eigen::Isometry3d t = Kabsch(s, d);
    std::vector<std::size_t> inliers;
    for (std::size_t k = 0; k < m; ++k) {
      if ((t * src.col(static_cast<Eigen::Index>(k)) - dst.col(static_cast<Eigen::Index>(k)))
              .squaredNorm() < d2)
        inliers.push_back(k);
    }
    if (inliers.size() > best_inliers.size()) best_inliers = std::move(inliers);
  }
  if (best_inliers.size() < static_cast<std::size_t>(min_inliers)) return std::nullopt;
  Eigen::Matrix3Xd s(3, best_inliers.size()), d(3, best_inliers.size());
  for (std::size_t k = 0; k < best_inliers.size(); ++k) {
    s.col(static_cast<Eigen::Index>(k)) = src.col(static_cast<Eigen::Index>(best_inliers[k]));
    d.col(static_cast<Eigen::Index>(k)) = dst.col(static_cast<Eigen::Index>(best_inliers[k]));
  }
  FeatureFit fit;
  fit.target_from_source = Kabsch(s, d);
  fit.inliers = static_cast<int>(best_inliers.size());
  for (std::size_t k : best_inliers) {
    fit.source_points.push_back(src.col(static_cast<Eigen::Index>(k)));
    fit.target_points.push_back(dst.col(static_cast<Eigen::Index>(k)));
  }
  fit.matches = static_cast<int>(m);
  return fit;
}

}  // namespace somkb::mapping
