// SPDX-License-Identifier: BSD-3-Clause
#include "somkb/reason/timeline.h"

#include <algorithm>

namespace somkb::reason {

void PerceptionTimeline::Add(uint64_t object, const Detection& detection) {
  auto [it, inserted] = by_object_.try_emplace(object);
  if (inserted) objects_.push_back(object);
  it->second.push_back(detection);
  starts_.push_back(detection.start);
  ++perception_count_;
}

void PerceptionTimeline::Finish() {
  for (auto& [object, detections] : by_object_) {
    // Ties on start time keep the perception with the larger id last, so the
    // choice among simultaneous perceptions is deterministic.
    std::sort(detections.begin(), detections.end(), [](const Detection& a, const Detection& b) {
      return a.start < b.start || (a.start == b.start && a.perception < b.perception);
    });
  }
  std::sort(starts_.begin(), starts_.end());
  starts_.erase(std::unique(starts_.begin(), starts_.end()), starts_.end());
}

const Detection* PerceptionTimeline::At(uint64_t object, double time) const {
  auto it = by_object_.find(object);
  if (it == by_object_.end()) return nullptr;
  const auto& d = it->second;
  // First perception starting after `time`; the one before it is valid.
  auto next = std::upper_bound(d.begin(), d.end(), time,
                               [](double t, const Detection& x) { return t < x.start; });
  if (next == d.begin()) return nullptr;
  return &*(next - 1);
}

const Detection* PerceptionTimeline::Latest(uint64_t object) const {
  auto it = by_object_.find(object);
  if (it == by_object_.end() || it->second.empty()) return nullptr;
  return &it->second.back();
}

const std::vector<Detection>& PerceptionTimeline::Of(uint64_t object) const {
  static const std::vector<Detection> kEmpty;
  auto it = by_object_.find(object);
  return it == by_object_.end() ? kEmpty : it->second;
}

double PerceptionTimeline::CanonicalTime(double time) const {
  auto next = std::upper_bound(starts_.begin(), starts_.end(), time);
  if (next == starts_.begin()) return -std::numeric_limits<double>::infinity();
  return *(next - 1);
}

}  // namespace somkb::reason
