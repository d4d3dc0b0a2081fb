// SPDX-License-Identifier: BSD-3-Clause
#include "somkb/geometry/spatial_index.h"

#include <algorithm>

namespace somkb::geometry {
namespace {
constexpr uint32_t kLeafSize = 4;

bool Intersects(const Eigen::AlignedBox3d& a, const Eigen::AlignedBox3d& b) {
  return (a.min().array() <= b.max().array()).all() && (b.min().array() <= a.max().array()).all();
}
}  // namespace

void SpatialIndex::Build(const std::vector<Eigen::AlignedBox3d>& items) {
  items_ = items;
  order_.resize(items_.size());
  for (uint32_t i = 0; i < order_.size(); ++i) order_[i] = i;
  nodes_.clear();
  nodes_.reserve(2 * items_.size() / kLeafSize + 2);
  if (!items_.empty()) BuildRange(0, static_cast<uint32_t>(items_.size()));
}

// Median split along the widest axis of the centroids; depth is O(log n).
uint32_t SpatialIndex::BuildRange(uint32_t begin, uint32_t end) {
  const uint32_t id = static_cast<uint32_t>(nodes_.size());
  nodes_.emplace_back();
  Eigen::AlignedBox3d bounds;
  Eigen::AlignedBox3d centers;
  for (uint32_t i = begin; i < end; ++i) {
    bounds.extend(items_[order_[i]]);
    centers.extend(items_[order_[i]].center());
  }
  nodes_[id].bounds = bounds;
  if (end - begin <= kLeafSize) {
    nodes_[id].first = begin;
    nodes_[id].count = end - begin;
    return id;
  }
  int axis = 0;
  centers.sizes().maxCoeff(&axis);
  const uint32_t mid = begin + (end - begin) / 2;
  std::nth_element(
      order_.begin() + begin, order_.begin() + mid, order_.begin() + end,
      [&](uint32_t a, uint32_t b) { return items_[a].center()[axis] < items_[b].center()[axis]; });
  const uint32_t left = BuildRange(begin, mid);
  const uint32_t right = BuildRange(mid, end);
  nodes_[id].first = left;
  nodes_[id].right = right;
  nodes_[id].count = 0;
  return id;
}

void SpatialIndex::Query(const Eigen::AlignedBox3d& region, std::vector<uint32_t>* out) const {
  auto overlaps = [&](const Eigen::AlignedBox3d& b) { return Intersects(b, region); };
  Walk(overlaps, overlaps, out);
}

void SpatialIndex::QueryContaining(const Eigen::Vector3d& lo,
                                   const Eigen::Vector3d& hi,
                                   std::vector<uint32_t>* out) const {
  auto contains = [&](const Eigen::AlignedBox3d& b) {
    return (b.min().array() <= lo.array()).all() && (b.max().array() >= hi.array()).all();
  };
  // A node whose bounds do not contain [lo, hi] holds no item that does.
  Walk(contains, contains, out);
}

void SpatialIndex::QueryWithin(const Eigen::AlignedBox3d& region,
                               std::vector<uint32_t>* out) const {
  Walk([&](const Eigen::AlignedBox3d& b) { return Intersects(b, region); },
       [&](const Eigen::AlignedBox3d& b) { return region.contains(b); }, out);
}

}  // namespace somkb::geometry
