// SPDX-License-Identifier: BSD-3-Clause
//
// The structure of a place as the laser sees it while the robot is in it
// (after Mozos et al. 2005, who classify places from laser features): the
// elongation of the walls the visit's scans hit (their end points, each cell
// of a grid counted once so that near walls do not outweigh far ones), the
// free width around the robot (nearest wall on its left plus on its right,
// median over the scans) and the doors sighted. A corridor is long and
// narrow; a room is compact. Discretised, these are evidence for the
// place category beside the objects, counted while mapping
// (PlaceConcepts::AddStructure).
//
// Thread safety: plain values.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <set>
#include <string>
#include <unordered_set>
#include <vector>

#include "somkb/cogmap/laser_doors.h"

namespace somkb::cogmap {

// The structural features, each discretised into a few bins; what the
// concepts count per category. Bin edges are fixed here so that a concepts
// file means the same wherever it is read.
enum StructureFeature { kElongation = 0, kWidth = 1, kDoors = 2 };
constexpr int kStructureFeatures = 3;
const char* StructureFeatureName(int feature);          // "elongation", "width", "doors"
int StructureFeatureFromName(const std::string& name);  // -1 if unknown
int StructureBinCount(int feature);
// The bin of `value` for `feature` (bins are [edge_k, edge_k+1)).
int StructureBin(int feature, double value);

using StructureBins = std::array<int, kStructureFeatures>;

// The kind of space a category's structure is counted under: "corridor", or
// "room" for every other category (KnowRob's Corridor beside
// RoomInAConstruction). The laser sees a place's shape, not its use: an
// office and a kitchen of the same size look alike, and statistics kept per
// room category would only add their sampling noise to the objects' evidence.
std::string StructureGroup(const std::string& category);

// The structure of the place being visited, accumulated scan by scan.
class PlaceStructure {
 public:
  struct Options {
    double max_range = 5.0;  // m, farther wall points are left out (real logs report up to 80 m)
    double cell = 0.1;       // m, grid of the wall points
    int door_min_hits = 3;   // a door hypothesis sighted fewer times is not counted
  };

  PlaceStructure() = default;
  explicit PlaceStructure(Options options) : options_(options) {}

  void Reset();
  // One scan taken in the place, with the tracker's state after it: the door
  // hypotheses sighted in this scan count for the place.
  void AddScan(const LaserScan& scan, const std::vector<DoorTrack>& tracks);
  // One wall point (map frame); a cell already holding one adds nothing.
  void AddPoint(const Eigen::Vector2d& p);
  // Counts a door directly (the door crossed to enter, known by its track id).
  void AddDoor(int track_id) { doors_.insert(track_id); }

  int scans() const { return scans_; }
  int points() const { return static_cast<int>(cells_.size()); }
  // Of the wall points so far, with lambda1 >= lambda2 the eigenvalues of
  // their covariance: sqrt(lambda1 / lambda2) (1 with fewer than 3 points).
  double Elongation() const;
  // Median over the scans of the nearest return at bearings in [0, 90] deg
  // plus the nearest in [-90, 0] deg (0 without scans): in a corridor about
  // its width wherever the robot faces, in a room about the room's size.
  double Width() const;
  // Door hypotheses sighted at least door_min_hits times (by the tracker's
  // count at the time of the call).
  int Doors(const std::vector<DoorTrack>& tracks) const;
  StructureBins Bins(const std::vector<DoorTrack>& tracks) const;

 private:
  Eigen::Vector2d Eigenvalues() const;  // lambda1, lambda2

  Options options_;
  int scans_ = 0;
  std::vector<double> widths_;
  std::unordered_set<int64_t> cells_;
  double n_ = 0, sx_ = 0, sy_ = 0, sxx_ = 0, sxy_ = 0, syy_ = 0;  // over the cells' points
  std::set<int> doors_;                                           // track ids
};

}  // namespace somkb::cogmap
