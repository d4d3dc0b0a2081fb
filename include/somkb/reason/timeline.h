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
// Thread safety: a built version is immutable and shareable across threads;
// SetObject changes only the version (copy) it is called on.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <optional>
#include <unordered_map>
#include <vector>

#include "somkb/reason/persistent_map.h"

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

  // Replaces every perception of `object` (none: it is no longer perceived).
  // A copy of the timeline is O(1) and shares what this does not change, so
  // a new version for a changed object costs O(its perceptions + log n).
  void SetObject(uint64_t object, std::vector<Detection> detections);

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
  // The latest start time of all (-infinity when there is none): at any time
  // from it on, every object is where its newest perception puts it.
  double LastStart() const;

  // Calls fn(object, perceptions) for every perceived object, by object id.
  template <class Fn>
  void ForEachObject(Fn&& fn) const {
    by_object_.ForEach(fn);
  }
  size_t object_count() const { return by_object_.size(); }
  size_t perception_count() const { return perception_count_; }

 private:
  void CountStarts(const std::vector<Detection>& detections, int sign);

  PersistentMap<std::vector<Detection>> by_object_;
  // OrderedKey(start) -> number of perceptions starting then.
  PersistentMap<uint32_t> starts_;
  size_t perception_count_ = 0;
  // Add() collects here until Finish().
  std::unordered_map<uint64_t, std::vector<Detection>> pending_;
};

}  // namespace somkb::reason
