// SPDX-License-Identifier: BSD-3-Clause
//
// A static bounding-volume hierarchy over axis-aligned boxes: the spatial
// index that keeps relation queries with unbound arguments from being
// quadratic. Built once per evaluated world state (one per distinct time a
// query asks about), then queried for all items overlapping a region.
//
// Thread safety: Build() is not thread-safe; a built index is immutable and
// may be queried from many threads at once.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

namespace somkb::geometry {

class SpatialIndex {
 public:
  // Indexes `items`; item i is reported as i by Query().
  void Build(const std::vector<Eigen::AlignedBox3d>& items);

  // Appends to `out` every item whose box intersects `region` (closed boxes,
  // so touching counts). Order is unspecified.
  void Query(const Eigen::AlignedBox3d& region, std::vector<uint32_t>* out) const;

  // Appends every item whose box contains the box [lo, hi] (lo may exceed hi
  // on an axis: a box shrunk past its centre). Whole subtrees whose bounds do
  // not contain it are skipped, so large query boxes are cheap.
  void QueryContaining(const Eigen::Vector3d& lo,
                       const Eigen::Vector3d& hi,
                       std::vector<uint32_t>* out) const;

  // Appends every item whose box lies inside `region`.
  void QueryWithin(const Eigen::AlignedBox3d& region, std::vector<uint32_t>* out) const;

  size_t size() const { return items_.size(); }

 private:
  struct Node {
    Eigen::AlignedBox3d bounds;
    uint32_t first = 0;  // leaf: first index into order_; inner: left child
    uint32_t count = 0;  // leaf: number of items; inner: 0
    uint32_t right = 0;  // inner: right child
  };
  uint32_t BuildRange(uint32_t begin, uint32_t end);
  // Depth-first walk: descends into the nodes whose bounds pass `node_ok`
  // and appends the items whose boxes pass `item_ok`.
  template <class NodeOk, class ItemOk>
  void Walk(NodeOk node_ok, ItemOk item_ok, std::vector<uint32_t>* out) const {
    if (nodes_.empty()) return;
    uint32_t stack[128];  // the tree is balanced: its depth is far below 128
    int top = 0;
    stack[top++] = 0;
    while (top > 0) {
      const Node& node = nodes_[stack[--top]];
      if (!node_ok(node.bounds)) continue;
      if (node.count > 0) {
        for (uint32_t i = node.first; i < node.first + node.count; ++i) {
          if (item_ok(items_[order_[i]])) out->push_back(order_[i]);
        }
      } else {
        stack[top++] = node.first;
        stack[top++] = node.right;
      }
    }
  }

  std::vector<Eigen::AlignedBox3d> items_;
  std::vector<uint32_t> order_;
  std::vector<Node> nodes_;
};

}  // namespace somkb::geometry
