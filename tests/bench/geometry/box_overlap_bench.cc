// SPDX-License-Identifier: BSD-3-Clause
//
// Box-box overlap: the separating-axis test (geometry::Overlap) against
// libccd's GJK and MPR, on the same random box pairs, printed as ns per pair
// (median of --reps runs) with the share of pairs on which each disagrees
// with SAT. libccd runs twice: on the boxes' 8 corners through
// geometry::ConvexOverlap (what a convex point set costs) and with an O(1)
// box support function (libccd's best case for boxes). Also times the exact
// IoU. Never asserted; the ctest is a smoke run.
// Usage: geometry_bench [--pairs 200000] [--reps 5] [--spread 1.0]
#include <ccd/ccd.h>
#include <ccd/vec3.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "geometry/box_test_util.h"
#include "somkb/geometry/convex.h"
#include "somkb/geometry/oriented_box.h"

namespace {

using somkb::geometry::OrientedBox;
using Clock = std::chrono::steady_clock;

void BoxSupport(const void* obj, const ccd_vec3_t* dir, ccd_vec3_t* out) {
  const OrientedBox& b = *static_cast<const OrientedBox*>(obj);
  const Eigen::Vector3d d(ccdVec3X(dir), ccdVec3Y(dir), ccdVec3Z(dir));
  const Eigen::Matrix3d r = b.pose.linear();
  Eigen::Vector3d p = b.center();
  for (int k = 0; k < 3; ++k) p += (r.col(k).dot(d) >= 0 ? 0.5 : -0.5) * b.size[k] * r.col(k);
  ccdVec3Set(out, p.x(), p.y(), p.z());
}

void BoxCenter(const void* obj, ccd_vec3_t* out) {
  const OrientedBox& b = *static_cast<const OrientedBox*>(obj);
  ccdVec3Set(out, b.center().x(), b.center().y(), b.center().z());
}

ccd_t BoxCcd() {
  ccd_t ccd;
  CCD_INIT(&ccd);
  ccd.support1 = BoxSupport;
  ccd.support2 = BoxSupport;
  ccd.center1 = BoxCenter;
  ccd.center2 = BoxCenter;
  ccd.max_iterations = 200;
  ccd.mpr_tolerance = 1e-9;
  return ccd;
}

struct Row {
  const char* name;
  double ns = 0;
  long disagree = 0;
};

}  // namespace

int main(int argc, char** argv) {
  long pairs = 200000;
  int reps = 5;
  double spread = 1.0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--pairs" && i + 1 < argc) {
      pairs = std::atol(argv[++i]);
    } else if (a == "--reps" && i + 1 < argc) {
      reps = std::atoi(argv[++i]);
    } else if (a == "--spread" && i + 1 < argc) {
      spread = std::atof(argv[++i]);
    } else {
      std::fprintf(stderr,
                   "unknown option %s; usage: geometry_bench [--pairs N] [--reps R] [--spread S]\n",
                   argv[i]);
      return 2;
    }
  }
  if (pairs < 1 || reps < 1 || !(spread > 0)) {
    std::fprintf(stderr, "--pairs and --reps must be >= 1 and --spread > 0\n");
    return 2;
  }
  std::mt19937 rng(42);
  std::vector<OrientedBox> a;
  std::vector<OrientedBox> b;
  std::vector<std::vector<Eigen::Vector3d>> ca;
  std::vector<std::vector<Eigen::Vector3d>> cb;
  for (long i = 0; i < pairs; ++i) {
    a.push_back(somkb::geometry::testing::RandomBox(rng, spread));
    b.push_back(somkb::geometry::testing::RandomBox(rng, spread));
    const auto c1 = a.back().Corners();
    const auto c2 = b.back().Corners();
    ca.emplace_back(c1.begin(), c1.end());
    cb.emplace_back(c2.begin(), c2.end());
  }
  std::vector<char> sat(static_cast<size_t>(pairs));
  long overlapping = 0;
  for (long i = 0; i < pairs; ++i) {
    sat[static_cast<size_t>(i)] =
        somkb::geometry::Overlap(a[static_cast<size_t>(i)], b[static_cast<size_t>(i)]);
    overlapping += sat[static_cast<size_t>(i)];
  }
  const ccd_t box_ccd = BoxCcd();
  // Each test returns its overlap answer for pair i.
  const std::vector<std::pair<const char*, std::function<bool(size_t)>>> tests = {
      {"SAT (geometry::Overlap)", [&](size_t i) { return somkb::geometry::Overlap(a[i], b[i]); }},
      {"libccd GJK, box support",
       [&](size_t i) { return ccdGJKIntersect(&a[i], &b[i], &box_ccd) != 0; }},
      {"libccd MPR, box support",
       [&](size_t i) { return ccdMPRIntersect(&a[i], &b[i], &box_ccd) != 0; }},
      {"libccd GJK, 8 corners (ConvexOverlap)",
       [&](size_t i) { return somkb::geometry::ConvexOverlap(ca[i], cb[i]); }},
      {"libccd MPR depth, 8 corners (ConvexPenetration)",
       [&](size_t i) { return somkb::geometry::ConvexPenetration(ca[i], cb[i]).has_value(); }},
      {"exact IoU (IntersectionVolume > 0)",
       [&](size_t i) { return somkb::geometry::IntersectionVolume(a[i], b[i]) > 0; }},
  };
  std::printf(
      "%ld random box pairs (centres in [-%.2g, %.2g]^3, sides 0.1-1.5 m), %.1f%% overlapping; "
      "median of %d\n",
      pairs, spread, spread, 100.0 * overlapping / pairs, reps);
  std::printf("%-48s %10s %12s %10s\n", "test", "ns/pair", "x SAT", "disagree");
  double sat_ns = 0;
  for (const auto& [name, fn] : tests) {
    std::vector<double> runs;
    long disagree = 0;
    for (int r = 0; r < reps; ++r) {
      disagree = 0;
      const auto t0 = Clock::now();
      for (size_t i = 0; i < static_cast<size_t>(pairs); ++i) {
        if (fn(i) != static_cast<bool>(sat[i])) ++disagree;
      }
      runs.push_back(std::chrono::duration<double, std::nano>(Clock::now() - t0).count() / pairs);
    }
    std::sort(runs.begin(), runs.end());
    const double ns = runs[runs.size() / 2];
    if (sat_ns == 0) sat_ns = ns;
    std::printf("%-48s %10.1f %12.2f %10ld\n", name, ns, ns / sat_ns, disagree);
  }
  return 0;
}
