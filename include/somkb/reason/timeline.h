// SPDX-License-Identifier: BSD-3-Clause
//
// The perception timeline: every object's timed perceptions ("Cup67 was seen
// at pose P at time T"), sorted by start time. The perception of an object
// valid at time T is the one with start(D) <= T < start(next D) -- defined for
// every past T, not only for the newest perception as in KnowRob hydro.
//
// Objects are keyed by an opaque 64-bit id (the store's term id of the
// object's IRI); perceptions likewise.
//
// Thread safety: built once, then immutable and shareable across threads.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <optional>
#include <unordered_map>
#include <vector>

namespace somkb::reason {

// One perception of an object: when it started and the pose it observed.
struct Detection {
  double start = 0;               // seconds (KnowRob timepoint_<seconds>)
  uint64_t perception = 0;        // id of the perception individual
  std::array<double, 16> pose{};  // row-major 4x4 (m00 .. m33)
};

class PerceptionTimeline {
 public:
  // Records a perception; order of calls does not matter.
  void Add(uint64_t object, const Detection& detection);
  // Sorts every object's perceptions; call once after the last Add().
  void Finish();

  // The perception of `object` valid at `time`, or nullptr when the object was
  // not yet perceived at that time (or never).
  const Detection* At(uint64_t object, double time) const;
  // The newest perception of `object`, or nullptr.
  const Detection* Latest(uint64_t object) const;
  // All perceptions of `object`, oldest first (empty when none).
  const std::vector<Detection>& Of(uint64_t object) const;

  // The world changes only at perception start times: maps `time` to the
  // latest start time <= time (-infinity when before every perception), so
  // that all times in one interval share one evaluated world state.
  double CanonicalTime(double time) const;

  // Objects that have at least one perception, in no particular order.
  const std::vector<uint64_t>& objects() const { return objects_; }
  size_t perception_count() const { return perception_count_; }

 private:
  std::unordered_map<uint64_t, std::vector<Detection>> by_object_;
  std::vector<uint64_t> objects_;
  std::vector<double> starts_;  // sorted unique start times
  size_t perception_count_ = 0;
};

}  // namespace somkb::reason
