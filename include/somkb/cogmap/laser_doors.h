// SPDX-License-Identifier: BSD-3-Clause
//
// Door detection in 2-D laser scans, as Vasudevan et al. do it: lines by
// split-and-merge, door-width gaps between collinear wall segments that the
// beams pass through, and door hypotheses tracked over scans with a
// likelihood (log-odds of hits against expected-but-missed sightings) so that
// one-off gaps do not become doors.
//
// Thread safety: ExtractLines/DetectDoors are pure; a DoorTracker is one per run.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "somkb/cogmap/place_graph.h"

namespace somkb::cogmap {

// One planar range scan and the pose it was taken from.
struct LaserScan {
  double timestamp = 0;        // s
  Pose2 pose;                  // sensor pose in the map frame
  double angle_min = 0;        // rad, bearing of beam 0 relative to the heading
  double angle_increment = 0;  // rad between beams
  double max_range = 40;       // m; readings at or beyond it are "no return"
  std::vector<float> ranges;   // m

  double Bearing(size_t i) const { return angle_min + angle_increment * static_cast<double>(i); }
  bool Valid(size_t i) const { return ranges[i] > 0.05 && ranges[i] < max_range; }
  // Beam i's end point in the sensor frame.
  Eigen::Vector2d Point(size_t i) const;
};

// A fitted line segment of a scan, in the sensor frame.
struct LineSegment {
  Eigen::Vector2d p0 = Eigen::Vector2d::Zero();  // end at the first beam
  Eigen::Vector2d p1 = Eigen::Vector2d::Zero();  // end at the last beam
  int first = 0;                                 // first beam index
  int last = 0;                                  // last beam index
  double Length() const { return (p1 - p0).norm(); }
};

struct SplitMergeOptions {
  double break_distance = 0.15;   // m, plus 3 beam spacings at the range: starts a new cluster
  double split_tolerance = 0.04;  // m, a point farther than this from its line splits it
  int min_points = 4;             // shorter segments are dropped
};

// Split-and-merge line extraction over the valid beams, in beam order.
std::vector<LineSegment> ExtractLines(const LaserScan& scan, const SplitMergeOptions& options);

struct DoorDetectorOptions {
  SplitMergeOptions lines;
  double min_width = 0.7;          // m, door gap between the flanking segments
  double max_width = 1.2;          // m
  double max_angle_deg = 10;       // between the flanking segments' directions
  double max_offset = 0.15;        // m, of one segment's end from the other's line
  double min_wall_length = 0.3;    // m, each flanking segment
  int max_skip = 3;                // segments between the flanks (seen through the gap)
  double behind_margin = 0.1;      // m, beams in the gap must end this far beyond it
  double min_through_share = 0.6;  // of the beams in the gap; the rest may hit the jambs
};

// A door opening found in one scan, in the map frame.
struct DoorCandidate {
  Eigen::Vector2d a = Eigen::Vector2d::Zero();  // end of the first flank (beam order)
  Eigen::Vector2d b = Eigen::Vector2d::Zero();  // start of the second flank
  double width = 0;                             // m
};

// Gaps of door width between two collinear wall segments through which the
// scan sees farther (or nothing): each is a door candidate.
std::vector<DoorCandidate> DetectDoors(const LaserScan& scan, const DoorDetectorOptions& options);

struct DoorTrackerOptions {
  double associate_distance = 0.4;  // m between centres
  double hit = 1.0;                 // log-odds added per sighting
  double miss = 0.4;                // log-odds removed when it should have been seen
  double confirm = 2.5;             // log-odds at which a hypothesis becomes a door
  int min_hits = 3;
  double drop_below = -1.0;        // unconfirmed hypotheses below this are dropped
  double visible_range = 5.0;      // m, farther doors are not expected to be seen
  double max_view_angle_deg = 60;  // from the door's normal; more oblique views are not expected
  double merge_distance = 0.5;     // m, confirmed doors whose centres are this close are one
  double new_pass_after = 30;      // s without a sighting: the next one is another pass
};

// A door hypothesis tracked over scans.
struct DoorTrack {
  int id = 0;
  Eigen::Vector2d a = Eigen::Vector2d::Zero();  // map frame
  Eigen::Vector2d b = Eigen::Vector2d::Zero();
  double width = 0;
  double log_odds = 0;
  int hits = 0;
  int misses = 0;
  bool confirmed = false;
  // Passes by the door: runs of sightings apart by more than new_pass_after.
  // A door kept as one over a log that comes back to it has passes > 1.
  int passes = 0;
  double last_seen = 0;  // s, scan timestamp of the latest sighting
  Eigen::Vector2d Centre() const { return 0.5 * (a + b); }
};

class DoorTracker {
 public:
  explicit DoorTracker(DoorTrackerOptions options = {}) : options_(options) {}

  // Folds in one scan's candidates: associated hypotheses gain, the others
  // that this scan should have seen lose; new candidates start hypotheses.
  void Update(const LaserScan& scan, const std::vector<DoorCandidate>& candidates);
  const std::vector<DoorTrack>& tracks() const { return tracks_; }
  std::vector<DoorTrack> Confirmed() const;

 private:
  bool ShouldSee(const LaserScan& scan, const DoorTrack& t) const;

  DoorTrackerOptions options_;
  std::vector<DoorTrack> tracks_;
  int next_id_ = 1;
};

}  // namespace somkb::cogmap
