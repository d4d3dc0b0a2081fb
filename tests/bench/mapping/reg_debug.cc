// SPDX-License-Identifier: BSD-3-Clause
//
// Pair diagnostics for wide-baseline registration (issue 15): for each pair
// (i, i+stride) of a capture with truth, the ORB matches, how many agree with
// the true motion, the feature fit's error, and ICP's result from the fit and
// from the truth. --png writes the matches of one pair side by side.
//
// Usage: reg_debug CAPTURE [--stride K] [--png I J OUT.png] [--ref POSES.txt]
#include <Eigen/Geometry>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "ref_poses.h"
#include "somkb/mapping/capture.h"
#include "somkb/mapping/import.h"
#include "somkb/mapping/preprocess.h"
#include "somkb/mapping/registration.h"

using namespace somkb::mapping;  // NOLINT: a driver program

namespace {

void Err(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double& mm, double& deg) {
  const Eigen::Isometry3d d = a.inverse() * b;
  mm = d.translation().norm() * 1000;
  deg = Eigen::AngleAxisd(d.linear()).angle() * 180 / M_PI;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) return 2;
  std::string dir = argv[1];
  std::size_t stride = 4;
  int pi = -1, pj = -1;
  std::string png, refpath;
  for (int a = 2; a < argc; ++a) {
    std::string s = argv[a];
    if (s == "--stride") stride = std::atoi(argv[++a]);
    if (s == "--png") {
      pi = std::atoi(argv[++a]);
      pj = std::atoi(argv[++a]);
      png = argv[++a];
    }
    if (s == "--ref") refpath = argv[++a];
  }
  auto cap = Capture::Open(dir);
  if (!cap.ok()) {
    std::printf("%s\n", cap.status().ToString().c_str());
    return 1;
  }
  std::vector<Eigen::Isometry3d> ref;
  if (!refpath.empty()) ref = bench::ReadRefPoses(refpath);
  ImportOptions opt;
  std::vector<View> raw;
  std::vector<ProcessedView> views;
  std::vector<std::size_t> index;
  for (std::size_t i = 0; i < cap->size(); i += stride) {
    auto v = cap->LoadView(i);
    if (!v.ok()) {
      std::printf("%s\n", v.status().ToString().c_str());
      return 1;
    }
    auto p = Preprocess(*v, opt.preprocess);
    if (!p.ok()) return 1;
    if (!ref.empty()) p->info.truth = ref[i];
    raw.push_back(std::move(*v));
    views.push_back(std::move(*p));
    index.push_back(i);
  }
  std::printf("%zu views, %zu features in view 0\n", views.size(), views[0].features.points.size());
  for (std::size_t k = 0; k + 1 < views.size(); ++k) {
    const ProcessedView& t = views[k];
    const ProcessedView& s = views[k + 1];
    if (!t.info.truth || !s.info.truth) continue;
    const Eigen::Isometry3d truth = t.info.truth->inverse() * *s.info.truth;
    // Truth inliers among all nearest matches (ratio 1).
    auto fit = FitFeatures(s.features, t.features, 3, 0.03);
    double mm = -1, deg = -1;
    if (fit) Err(fit->target_from_source, truth, mm, deg);
    // ICP from the fit and from truth.
    double fmm = -1, fdeg = -1, tmm = -1, tdeg = -1;
    PairQuality fq, tq;
    if (fit) {
      auto r = RegisterPointToPlane(s.levels, t.levels, opt.preprocess.icp_levels,
                                    fit->target_from_source, opt.icp);
      if (r.ok()) {
        Err(r->target_from_source, truth, fmm, fdeg);
        fq = r->quality;
      }
    }
    double amm = -1, adeg = -1, res_truth = 0, res_fit = 0;
    PairQuality aq;
    if (fit) {
      IcpAnchors an{fit->source_points, fit->target_points};
      auto ra = RegisterPointToPlane(s.levels, t.levels, opt.preprocess.icp_levels,
                                     fit->target_from_source, opt.icp, &an);
      if (ra.ok()) {
        Err(ra->target_from_source, truth, amm, adeg);
        aq = ra->quality;
      }
      for (std::size_t q = 0; q < an.source.size(); ++q) {
        res_truth += (truth * an.source[q] - an.target[q]).norm();
        res_fit += (fit->target_from_source * an.source[q] - an.target[q]).norm();
      }
      res_truth /= std::max<std::size_t>(1, an.source.size());
      res_fit /= std::max<std::size_t>(1, an.source.size());
    }
    std::printf(
        "   anchored ICP: fit %.2f rmse %.1f err %.0f mm %.1f deg; inlier residual truth %.0f mm, "
        "fit %.0f mm\n",
        aq.fitness, aq.inlier_rmse * 1000, amm, adeg, res_truth * 1000, res_fit * 1000);
    auto r = RegisterPointToPlane(s.levels, t.levels, opt.preprocess.icp_levels, truth, opt.icp);
    if (r.ok()) {
      Err(r->target_from_source, truth, tmm, tdeg);
      tq = r->quality;
    }
    std::printf(
        "%zu->%zu: step %.0f mm %.1f deg | fit %d/%d inliers, err %.0f mm %.1f deg | ICP from fit: "
        "fit %.2f rmse %.1f err %.0f mm %.1f deg | ICP from truth: fit %.2f rmse %.1f err %.0f "
        "mm %.1f deg\n",
        index[k + 1], index[k], truth.translation().norm() * 1000,
        Eigen::AngleAxisd(truth.linear()).angle() * 180 / M_PI, fit ? fit->inliers : 0,
        fit ? fit->matches : 0, mm, deg, fq.fitness, fq.inlier_rmse * 1000, fmm, fdeg, tq.fitness,
        tq.inlier_rmse * 1000, tmm, tdeg);
  }
  if (!png.empty()) {
    std::size_t a = pi, b = pj;  // indices into the strided list
    const View& va = raw[a];
    const View& vb = raw[b];
    auto to_mat = [](const View& v) {
      cv::Mat m(v.height, v.width, CV_8UC3);
      for (int r = 0; r < v.height; ++r)
        for (int c = 0; c < v.width; ++c) {
          const std::uint8_t g = v.gray[static_cast<std::size_t>(r) * v.width + c];
          m.at<cv::Vec3b>(r, c) = {g, g, g};
        }
      return m;
    };
    auto pixel_of = [](const View& v) {
      std::map<std::tuple<float, float, float>, cv::Point> m;
      for (int r = 0; r < v.height; ++r)
        for (int c = 0; c < v.width; ++c) {
          const auto& p = v.points[static_cast<std::size_t>(r) * v.width + c];
          if (p.allFinite()) m[{p.x(), p.y(), p.z()}] = cv::Point(c, r);
        }
      return m;
    };
    cv::Mat left = to_mat(va), right = to_mat(vb), out;
    cv::hconcat(left, right, out);
    auto pa = pixel_of(va), pb = pixel_of(vb);
    const auto& fa = views[a].features;
    const auto& fb = views[b].features;
    for (const auto& p : fa.points) {
      auto it = pa.find({p.x(), p.y(), p.z()});
      if (it != pa.end()) cv::circle(out, it->second, 2, {255, 0, 0}, 1);
    }
    for (const auto& p : fb.points) {
      auto it = pb.find({p.x(), p.y(), p.z()});
      if (it != pb.end()) cv::circle(out, it->second + cv::Point(va.width, 0), 2, {255, 0, 0}, 1);
    }
    // Matches via FitFeatures' inlier motion: a match is drawn green when the
    // fit maps it within 3 cm, red otherwise (nearest mutual descriptor).
    auto fit = FitFeatures(fb, fa, 3, 0.03);
    Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();
    if (va.info.truth && vb.info.truth) truth = va.info.truth->inverse() * *vb.info.truth;
    if (!ref.empty()) truth = ref[index[a]].inverse() * ref[index[b]];
    int good = 0, total = 0;
    for (std::size_t i = 0; i < fb.points.size(); ++i) {
      int best = -1, d1 = 1 << 30, d2 = 1 << 30;
      for (std::size_t j = 0; j < fa.points.size(); ++j) {
        int d = 0;
        for (int q = 0; q < 32; ++q)
          d += __builtin_popcount(fb.descriptors[i][q] ^ fa.descriptors[j][q]);
        if (d < d1) {
          d2 = d1;
          d1 = d;
          best = static_cast<int>(j);
        } else if (d < d2)
          d2 = d;
      }
      if (best < 0 || d1 >= 64 || d1 >= 0.8 * d2) continue;
      ++total;
      const bool ok =
          (truth * fb.points[i].cast<double>() - fa.points[best].cast<double>()).norm() < 0.03;
      good += ok;
      auto ia = pa.find({fa.points[best].x(), fa.points[best].y(), fa.points[best].z()});
      auto ib = pb.find({fb.points[i].x(), fb.points[i].y(), fb.points[i].z()});
      if (ia == pa.end() || ib == pb.end()) continue;
      cv::line(out, ia->second, ib->second + cv::Point(va.width, 0),
               ok ? cv::Scalar(0, 255, 0) : cv::Scalar(0, 0, 255), 1);
    }
    std::printf("png: %zu/%zu features, %d ratio matches, %d agree with truth; fit %d inliers\n",
                fa.points.size(), fb.points.size(), total, good, fit ? fit->inliers : 0);
    cv::imwrite(png, out);
  }
  return 0;
}
