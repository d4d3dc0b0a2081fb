// SPDX-License-Identifier: BSD-3-Clause
//
// Split-and-merge lines, door gaps and door tracking.
#include "somkb/cogmap/laser_doors.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace somkb::cogmap {
namespace {

constexpr double kDeg = std::numbers::pi / 180;

struct Line {
  Eigen::Vector2d centre;
  Eigen::Vector2d dir;  // unit
};

// Total least squares over pts[first..last].
Line FitLine(const std::vector<Eigen::Vector2d>& pts, int first, int last) {
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  for (int k = first; k <= last; ++k) c += pts[k];
  c /= (last - first + 1);
  double sxx = 0, sxy = 0, syy = 0;
  for (int k = first; k <= last; ++k) {
    const Eigen::Vector2d d = pts[k] - c;
    sxx += d.x() * d.x();
    sxy += d.x() * d.y();
    syy += d.y() * d.y();
  }
  // The scatter matrix's principal eigenvector, in closed form (no trig).
  const double half = 0.5 * (sxx - syy);
  const double lambda = 0.5 * (sxx + syy) + std::sqrt(half * half + sxy * sxy);
  Eigen::Vector2d dir(sxy, lambda - sxx);
  const Eigen::Vector2d other(lambda - syy, sxy);
  if (other.squaredNorm() > dir.squaredNorm()) dir = other;
  const double norm = dir.norm();
  return {c, norm > 1e-12 ? Eigen::Vector2d(dir / norm) : Eigen::Vector2d(1, 0)};
}

double DistanceToLine(const Line& l, const Eigen::Vector2d& p) {
  const Eigen::Vector2d d = p - l.centre;
  return std::abs(l.dir.x() * d.y() - l.dir.y() * d.x());
}

Eigen::Vector2d Project(const Line& l, const Eigen::Vector2d& p) {
  return l.centre + l.dir * l.dir.dot(p - l.centre);
}

// Recursive split of pts[first..last] at the farthest point from the chord.
void Split(const std::vector<Eigen::Vector2d>& pts,
           int first,
           int last,
           double tolerance,
           std::vector<std::pair<int, int>>* out) {
  if (last - first < 2) {
    out->emplace_back(first, last);
    return;
  }
  const Eigen::Vector2d a = pts[first], b = pts[last];
  const Eigen::Vector2d ab = b - a;
  const double len = ab.norm();
  int worst = -1;
  double worst_d = 0;
  for (int k = first + 1; k < last; ++k) {
    const Eigen::Vector2d ap = pts[k] - a;
    const double d = len > 1e-9 ? std::abs(ab.x() * ap.y() - ab.y() * ap.x()) / len : ap.norm();
    if (d > worst_d) {
      worst_d = d;
      worst = k;
    }
  }
  if (worst_d <= tolerance) {
    out->emplace_back(first, last);
    return;
  }
  Split(pts, first, worst, tolerance, out);
  Split(pts, worst, last, tolerance, out);
}

bool FitsLine(const std::vector<Eigen::Vector2d>& pts, int first, int last, double tolerance) {
  const Line l = FitLine(pts, first, last);
  for (int k = first; k <= last; ++k) {
    if (DistanceToLine(l, pts[k]) > tolerance) return false;
  }
  return true;
}

// The cosines and sines of a scan's beam bearings: logs keep one beam
// geometry throughout, so the table is computed once per thread and geometry
// (sin/cos per beam was the largest cost of a scan).
const std::vector<Eigen::Vector2d>& BeamDirections(const LaserScan& scan) {
  struct Table {
    size_t n = 0;
    double angle_min = 0, angle_increment = 0;
    std::vector<Eigen::Vector2d> dirs;
  };
  thread_local Table table;
  if (table.n != scan.ranges.size() || table.angle_min != scan.angle_min ||
      table.angle_increment != scan.angle_increment) {
    table.n = scan.ranges.size();
    table.angle_min = scan.angle_min;
    table.angle_increment = scan.angle_increment;
    table.dirs.resize(table.n);
    for (size_t i = 0; i < table.n; ++i) {
      const double a = scan.Bearing(i);
      table.dirs[i] = Eigen::Vector2d(std::cos(a), std::sin(a));
    }
  }
  return table.dirs;
}

// The valid beams' end points (sensor frame) in beam order, with their beam
// indices and the cluster breaks between them.
struct ScanPoints {
  std::vector<Eigen::Vector2d> pts;
  std::vector<int> beam;
  std::vector<int> cluster_start;  // indices into pts; the last is pts.size()
  std::vector<int> index_of_beam;  // beam -> index into pts, -1 for invalid beams
};

void CollectPoints(const LaserScan& scan, const SplitMergeOptions& options, ScanPoints* out) {
  const std::vector<Eigen::Vector2d>& dirs = BeamDirections(scan);
  out->pts.clear();
  out->beam.clear();
  out->cluster_start.clear();
  out->index_of_beam.assign(scan.ranges.size(), -1);
  const double spacing = 3 * std::abs(scan.angle_increment);
  bool gap = true;
  for (size_t i = 0; i < scan.ranges.size(); ++i) {
    if (!scan.Valid(i)) {
      gap = true;
      continue;
    }
    const Eigen::Vector2d p = static_cast<double>(scan.ranges[i]) * dirs[i];
    if (!gap && !out->pts.empty()) {
      const double limit = options.break_distance + spacing * scan.ranges[i];
      if ((p - out->pts.back()).squaredNorm() > limit * limit) gap = true;
    }
    if (gap) out->cluster_start.push_back(static_cast<int>(out->pts.size()));
    gap = false;
    out->index_of_beam[i] = static_cast<int>(out->pts.size());
    out->pts.push_back(p);
    out->beam.push_back(static_cast<int>(i));
  }
  out->cluster_start.push_back(static_cast<int>(out->pts.size()));
}

std::vector<LineSegment> LinesOf(const ScanPoints& sp, const SplitMergeOptions& options) {
  const std::vector<Eigen::Vector2d>& pts = sp.pts;
  std::vector<std::pair<int, int>> pieces, split, merged;
  for (size_t c = 0; c + 1 < sp.cluster_start.size(); ++c) {
    const int first = sp.cluster_start[c], last = sp.cluster_start[c + 1] - 1;
    if (last - first + 1 < options.min_points) continue;
    split.clear();
    Split(pts, first, last, options.split_tolerance, &split);
    // Merge: neighbours in one cluster that together still fit one line.
    merged.clear();
    for (const auto& s : split) {
      if (!merged.empty() &&
          FitsLine(pts, merged.back().first, s.second, options.split_tolerance)) {
        merged.back().second = s.second;
      } else {
        merged.push_back(s);
      }
    }
    pieces.insert(pieces.end(), merged.begin(), merged.end());
  }
  std::vector<LineSegment> out;
  out.reserve(pieces.size());
  for (const auto& [first, last] : pieces) {
    // Split points are shared by both halves; keep the segment's own span.
    if (last - first + 1 < options.min_points) continue;
    const Line l = FitLine(pts, first, last);
    LineSegment s;
    s.p0 = Project(l, pts[first]);
    s.p1 = Project(l, pts[last]);
    s.first = sp.beam[first];
    s.last = sp.beam[last];
    out.push_back(s);
  }
  return out;
}

}  // namespace

Eigen::Vector2d LaserScan::Point(size_t i) const {
  const double a = Bearing(i);
  return {ranges[i] * std::cos(a), ranges[i] * std::sin(a)};
}

std::vector<LineSegment> ExtractLines(const LaserScan& scan, const SplitMergeOptions& options) {
  ScanPoints sp;
  CollectPoints(scan, options, &sp);
  return LinesOf(sp, options);
}

std::vector<DoorCandidate> DetectDoors(const LaserScan& scan, const DoorDetectorOptions& options) {
  thread_local ScanPoints sp;  // reused: a run calls this once per scan
  CollectPoints(scan, options.lines, &sp);
  const std::vector<LineSegment> lines = LinesOf(sp, options.lines);
  std::vector<DoorCandidate> out;
  const double cos_max = std::cos(options.max_angle_deg * kDeg);
  for (size_t i = 0; i < lines.size(); ++i) {
    const LineSegment& s1 = lines[i];
    if (s1.Length() < options.min_wall_length) continue;
    const Line l1{0.5 * (s1.p0 + s1.p1), (s1.p1 - s1.p0).normalized()};
    for (size_t j = i + 1; j < lines.size() && j <= i + 1 + options.max_skip; ++j) {
      const LineSegment& s2 = lines[j];
      if (s2.Length() < options.min_wall_length) continue;
      const Line l2{0.5 * (s2.p0 + s2.p1), (s2.p1 - s2.p0).normalized()};
      if (std::abs(l1.dir.dot(l2.dir)) < cos_max) continue;
      const Eigen::Vector2d e = s1.p1, s = s2.p0;
      if (DistanceToLine(l1, s) > options.max_offset ||
          DistanceToLine(l2, e) > options.max_offset) {
        continue;
      }
      const double width = (s - e).norm();
      if (width < options.min_width || width > options.max_width) continue;
      // The gap must run along the wall, not across it.
      if (std::abs(l1.dir.dot((s - e) / width)) < cos_max) continue;
      // Every beam between the flanks ends beyond the gap line (or returns nothing).
      const Eigen::Vector2d n(-(s - e).y() / width, (s - e).x() / width);
      const double sensor_side = n.dot(-e);  // sign of the sensor's side of the gap line
      // Most of the beams between the flanks end beyond the gap line (or
      // return nothing); a few may hit the jambs' sides (walls have a
      // thickness), none may end well in front of it (an obstacle).
      int through = 0, jamb = 0;
      bool blocked = false;
      for (int k = s1.last + 1; k < s2.first && !blocked; ++k) {
        if (sp.index_of_beam[k] < 0) {
          ++through;
          continue;
        }
        const double behind = n.dot(sp.pts[sp.index_of_beam[k]] - e) * (sensor_side > 0 ? -1 : 1);
        if (behind > options.behind_margin) {
          ++through;
        } else if (behind > -options.max_offset) {
          ++jamb;
        } else {
          blocked = true;
        }
      }
      if (blocked || through == 0 || through < options.min_through_share * (through + jamb)) {
        continue;
      }
      DoorCandidate d;
      d.a = scan.pose.Apply(e);
      d.b = scan.pose.Apply(s);
      d.width = width;
      out.push_back(d);
      break;  // s1's far end has its door
    }
  }
  return out;
}

bool DoorTracker::ShouldSee(const LaserScan& scan, const DoorTrack& t) const {
  const Eigen::Vector2d c = t.Centre() - Eigen::Vector2d(scan.pose.x, scan.pose.y);
  const double dist = c.norm();
  if (dist < 0.5 || dist > options_.visible_range) return false;
  const double bearing = WrapAngle(std::atan2(c.y(), c.x()) - scan.pose.theta);
  const double lo = std::min(scan.angle_min, scan.Bearing(scan.ranges.size() - 1));
  const double hi = std::max(scan.angle_min, scan.Bearing(scan.ranges.size() - 1));
  if (bearing < lo + 5 * kDeg || bearing > hi - 5 * kDeg) return false;
  const Eigen::Vector2d along = (t.b - t.a).normalized();
  const Eigen::Vector2d normal(-along.y(), along.x());
  if (std::abs(normal.dot(c / dist)) < std::cos(options_.max_view_angle_deg * kDeg)) return false;
  const long k = std::lround((bearing - scan.angle_min) / scan.angle_increment);
  if (k < 0 || k >= static_cast<long>(scan.ranges.size())) return false;
  // Occluded by something nearer: not expected.
  return !scan.Valid(k) || scan.ranges[k] >= dist - 0.2;
}

void DoorTracker::Update(const LaserScan& scan, const std::vector<DoorCandidate>& candidates) {
  std::vector<bool> seen(tracks_.size(), false);
  for (const DoorCandidate& cand : candidates) {
    const Eigen::Vector2d centre = 0.5 * (cand.a + cand.b);
    const Eigen::Vector2d dir = (cand.b - cand.a).normalized();
    int best = -1;
    double best_d = options_.associate_distance;
    for (size_t t = 0; t < tracks_.size(); ++t) {
      const double d = (tracks_[t].Centre() - centre).norm();
      const Eigen::Vector2d tdir = (tracks_[t].b - tracks_[t].a).normalized();
      if (d < best_d && std::abs(tdir.dot(dir)) > std::cos(20 * kDeg)) {
        best_d = d;
        best = static_cast<int>(t);
      }
    }
    if (best < 0) {
      DoorTrack t;
      t.id = next_id_++;
      t.a = cand.a;
      t.b = cand.b;
      t.width = cand.width;
      t.log_odds = options_.hit;
      t.hits = 1;
      t.passes = 1;
      t.last_seen = scan.timestamp;
      tracks_.push_back(t);
      seen.push_back(true);
      continue;
    }
    DoorTrack& t = tracks_[best];
    if (seen[best]) continue;  // one sighting per scan
    seen[best] = true;
    Eigen::Vector2d a = cand.a, b = cand.b;
    if ((a - t.a).norm() + (b - t.b).norm() > (a - t.b).norm() + (b - t.a).norm()) std::swap(a, b);
    const double w = 1.0 / std::min(t.hits + 1, 20);  // running mean, then a slow filter
    t.a += w * (a - t.a);
    t.b += w * (b - t.b);
    t.width = (t.b - t.a).norm();
    t.log_odds += options_.hit;
    ++t.hits;
    if (scan.timestamp - t.last_seen > options_.new_pass_after) ++t.passes;
    t.last_seen = scan.timestamp;
  }
  for (size_t t = 0; t < seen.size(); ++t) {
    if (seen[t] || !ShouldSee(scan, tracks_[t])) continue;
    tracks_[t].log_odds -= options_.miss;
    ++tracks_[t].misses;
  }
  for (DoorTrack& t : tracks_) {
    if (!t.confirmed && t.log_odds >= options_.confirm && t.hits >= options_.min_hits) {
      t.confirmed = true;
    }
  }
  std::erase_if(tracks_, [&](const DoorTrack& t) {
    return !t.confirmed && t.log_odds < options_.drop_below;
  });
  // Two confirmed hypotheses of one door (seen from its two sides) become one.
  for (size_t i = 0; i < tracks_.size(); ++i) {
    for (size_t j = i + 1; j < tracks_.size(); ++j) {
      if (!tracks_[i].confirmed || !tracks_[j].confirmed) continue;
      if ((tracks_[i].Centre() - tracks_[j].Centre()).norm() > options_.merge_distance) continue;
      DoorTrack& keep = tracks_[i].hits >= tracks_[j].hits ? tracks_[i] : tracks_[j];
      DoorTrack& drop = &keep == &tracks_[i] ? tracks_[j] : tracks_[i];
      keep.hits += drop.hits;
      // Seen from its two sides on different passes: those are passes of one door.
      if (std::abs(keep.last_seen - drop.last_seen) > options_.new_pass_after) {
        keep.passes += drop.passes;
      } else {
        keep.passes = std::max(keep.passes, drop.passes);
      }
      keep.last_seen = std::max(keep.last_seen, drop.last_seen);
      keep.log_odds = std::max(keep.log_odds, drop.log_odds);
      drop.confirmed = false;
      drop.log_odds = -1e9;
    }
  }
  std::erase_if(tracks_, [](const DoorTrack& t) { return t.log_odds <= -1e8; });
}

std::vector<DoorTrack> DoorTracker::Confirmed() const {
  std::vector<DoorTrack> out;
  for (const DoorTrack& t : tracks_) {
    if (t.confirmed) out.push_back(t);
  }
  return out;
}

}  // namespace somkb::cogmap
