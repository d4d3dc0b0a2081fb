// SPDX-License-Identifier: BSD-3-Clause
//
// A picture of the cognitive map: an occupancy grid built from the laser
// scans (free along each beam, occupied at its end), with the place graph
// drawn over it: doors as a green pair of ends (the red one is the reference
// of the place entered), place nodes as circles coloured by category and
// linked to their doors, objects as blue triangles.
//
// Thread safety: plain values.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "somkb/base/status.h"
#include "somkb/cogmap/mapper.h"

namespace somkb::cogmap {

class OccupancyGrid {
 public:
  // A grid covering every beam end (capped at max_beam m) of `scans`, with
  // cells of `resolution` m, grown so that the longer side has at most
  // max_cells cells.
  static OccupancyGrid FromScans(const std::vector<LaserScan>& scans,
                                 double resolution = 0.05,
                                 int max_cells = 1600,
                                 double max_beam = 15.0);

  int width() const { return width_; }
  int height() const { return height_; }
  double resolution() const { return resolution_; }
  // Cell of a map point (x right, y up in the picture); may be outside.
  Eigen::Vector2i Cell(const Eigen::Vector2d& p) const;
  // Log-odds of occupancy (> 0 occupied, < 0 free, 0 unknown).
  float at(int x, int y) const { return cells_[static_cast<size_t>(y) * width_ + x]; }

 private:
  void Integrate(const LaserScan& scan, double max_beam);
  Eigen::Vector2d origin_ = Eigen::Vector2d::Zero();  // map point of cell (0, 0)'s corner
  double resolution_ = 0.05;
  int width_ = 0, height_ = 0;
  std::vector<float> cells_;
};

// The RGB picture (row 0 at the top) of `grid` with the mapper's place graph.
std::vector<uint8_t> RenderPlaceGraph(const OccupancyGrid& grid, const CogMapper& mapper);

// Writes an 8-bit RGB PNG (zlib); an IOError names the path on failure.
Status WritePng(const std::string& path, const std::vector<uint8_t>& rgb, int width, int height);

}  // namespace somkb::cogmap
