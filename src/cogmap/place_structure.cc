// SPDX-License-Identifier: BSD-3-Clause
//
// Laser structure of a place: the walls seen and the doors sighted.
#include "somkb/cogmap/place_structure.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

namespace somkb::cogmap {
namespace {

// Bin edges (bins [edge_k, edge_k+1)), chosen on the training floors' visits
// (seeds 1000000 on; cogmap_figures --structure prints their spread): a
// corridor's walls are two long lines about 2 m apart, a room's a box about
// as wide as it is deep.
const std::vector<double>& Edges(int feature) {
  static const std::vector<double> elongation = {1.3, 1.6};
  static const std::vector<double> width = {1.9, 2.3};
  static const std::vector<double> doors = {2, 3};
  static const std::vector<double> none;
  switch (feature) {
    case kElongation:
      return elongation;
    case kWidth:
      return width;
    case kDoors:
      return doors;
    default:
      return none;
  }
}

}  // namespace

const char* StructureFeatureName(int feature) {
  switch (feature) {
    case kElongation:
      return "elongation";
    case kWidth:
      return "width";
    case kDoors:
      return "doors";
    default:
      return "?";
  }
}

int StructureFeatureFromName(const std::string& name) {
  for (int f = 0; f < kStructureFeatures; ++f) {
    if (name == StructureFeatureName(f)) return f;
  }
  return -1;
}

std::string StructureGroup(const std::string& category) {
  return category == "corridor" ? "corridor" : "room";
}

int StructureBinCount(int feature) { return static_cast<int>(Edges(feature).size()) + 1; }

int StructureBin(int feature, double value) {
  const std::vector<double>& e = Edges(feature);
  return static_cast<int>(std::upper_bound(e.begin(), e.end(), value) - e.begin());
}

void PlaceStructure::Reset() {
  scans_ = 0;
  widths_.clear();
  cells_.clear();
  n_ = sx_ = sy_ = sxx_ = sxy_ = syy_ = 0;
  doors_.clear();
}

void PlaceStructure::AddPoint(const Eigen::Vector2d& p) {
  const int64_t i = static_cast<int64_t>(std::floor(p.x() / options_.cell));
  const int64_t j = static_cast<int64_t>(std::floor(p.y() / options_.cell));
  if (!cells_.insert(i * 4194304 + j).second) return;
  n_ += 1;
  sx_ += p.x();
  sy_ += p.y();
  sxx_ += p.x() * p.x();
  sxy_ += p.x() * p.y();
  syy_ += p.y() * p.y();
}

void PlaceStructure::AddScan(const LaserScan& scan, const std::vector<DoorTrack>& tracks) {
  ++scans_;
  constexpr double kQuarter = 1.5707963267948966 + 1e-9;
  double left = -1, right = -1;
  for (size_t i = 0; i < scan.ranges.size(); ++i) {
    if (!scan.Valid(i)) continue;
    const double b = scan.Bearing(i), r = scan.ranges[i];
    if (b >= -1e-9 && b <= kQuarter && (left < 0 || r < left)) left = r;
    if (b <= 1e-9 && b >= -kQuarter && (right < 0 || r < right)) right = r;
    if (r <= options_.max_range) AddPoint(scan.pose.Apply(scan.Point(i)));
  }
  // A side with no return is as open as the laser reaches.
  widths_.push_back((left < 0 ? scan.max_range : left) + (right < 0 ? scan.max_range : right));
  for (const DoorTrack& t : tracks) {
    if (t.last_seen == scan.timestamp && t.hits > 0) doors_.insert(t.id);
  }
}

Eigen::Vector2d PlaceStructure::Eigenvalues() const {
  if (n_ < 3) return {1, 1};
  const double mx = sx_ / n_, my = sy_ / n_;
  Eigen::Matrix2d c;
  c(0, 0) = sxx_ / n_ - mx * mx;
  c(1, 1) = syy_ / n_ - my * my;
  c(0, 1) = c(1, 0) = sxy_ / n_ - mx * my;
  const Eigen::Vector2d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(c).eigenvalues();
  return {std::max(ev(1), 0.0), std::max(ev(0), 0.0)};
}

double PlaceStructure::Elongation() const {
  const Eigen::Vector2d ev = Eigenvalues();
  if (ev(1) <= 1e-12) return ev(0) <= 1e-12 ? 1.0 : 1e6;
  return std::sqrt(ev(0) / ev(1));
}

double PlaceStructure::Width() const {
  if (widths_.empty()) return 0;
  std::vector<double> w = widths_;
  const auto mid = w.begin() + static_cast<std::ptrdiff_t>(w.size() / 2);
  std::nth_element(w.begin(), mid, w.end());
  return *mid;
}

int PlaceStructure::Doors(const std::vector<DoorTrack>& tracks) const {
  int n = 0;
  for (const DoorTrack& t : tracks) {
    n += doors_.count(t.id) && t.hits >= options_.door_min_hits;
  }
  return n;
}

StructureBins PlaceStructure::Bins(const std::vector<DoorTrack>& tracks) const {
  return {StructureBin(kElongation, Elongation()), StructureBin(kWidth, Width()),
          StructureBin(kDoors, Doors(tracks))};
}

}  // namespace somkb::cogmap
