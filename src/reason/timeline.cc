// SPDX-License-Identifier: BSD-3-Clause
#include "somkb/reason/timeline.h"

#include <algorithm>
#include <cmath>

namespace somkb::reason {
namespace {

// Ties on start time keep the perception with the larger id last, so the
// choice among simultaneous perceptions is deterministic.
void SortDetections(std::vector<Detection>* d) {
  std::sort(d->begin(), d->end(), [](const Detection& a, const Detection& b) {
    return a.start < b.start || (a.start == b.start && a.perception < b.perception);
  });
}

}  // namespace

void PerceptionTimeline::Add(uint64_t object, const Detection& detection) {
  pending_[object].push_back(detection);
}

void PerceptionTimeline::Finish() {
  // By object id: consecutive ids share trie nodes, so each path is built once.
  std::vector<uint64_t> objects;
  objects.reserve(pending_.size());
  for (const auto& [object, d] : pending_) objects.push_back(object);
  std::sort(objects.begin(), objects.end());
  for (uint64_t object : objects) {
    std::vector<Detection> d = std::move(pending_[object]);
    if (const std::vector<Detection>* old = by_object_.Find(object)) {
      d.insert(d.end(), old->begin(), old->end());
    }
    SetObject(object, std::move(d));
  }
  pending_.clear();
}

void PerceptionTimeline::CountStarts(const std::vector<Detection>& detections, int sign) {
  for (const Detection& d : detections) {
    const uint64_t key = OrderedKey(d.start);
    const uint32_t* n = starts_.Find(key);
    const uint32_t count = (n != nullptr ? *n : 0) + static_cast<uint32_t>(sign);
    if (count == 0) {
      starts_.Erase(key);
    } else {
      starts_.Set(key, count);
    }
  }
  if (sign > 0) {
    perception_count_ += detections.size();
  } else {
    perception_count_ -= detections.size();
  }
}

void PerceptionTimeline::SetObject(uint64_t object, std::vector<Detection> detections) {
  if (const std::vector<Detection>* old = by_object_.Find(object)) CountStarts(*old, -1);
  if (detections.empty()) {
    by_object_.Erase(object);
    return;
  }
  SortDetections(&detections);
  CountStarts(detections, +1);
  by_object_.Set(object, std::move(detections));
}

const Detection* PerceptionTimeline::At(uint64_t object, double time) const {
  const std::vector<Detection>* d = by_object_.Find(object);
  if (d == nullptr) return nullptr;
  // First perception starting after `time`; the one before it is valid.
  auto next = std::upper_bound(d->begin(), d->end(), time,
                               [](double t, const Detection& x) { return t < x.start; });
  if (next == d->begin()) return nullptr;
  return &*(next - 1);
}

const Detection* PerceptionTimeline::Latest(uint64_t object) const {
  const std::vector<Detection>* d = by_object_.Find(object);
  if (d == nullptr || d->empty()) return nullptr;
  return &d->back();
}

const std::vector<Detection>& PerceptionTimeline::Of(uint64_t object) const {
  static const std::vector<Detection> kEmpty;
  const std::vector<Detection>* d = by_object_.Find(object);
  return d == nullptr ? kEmpty : *d;
}

double PerceptionTimeline::CanonicalTime(double time) const {
  if (std::isnan(time)) return -std::numeric_limits<double>::infinity();
  auto floor = starts_.Floor(OrderedKey(time));
  if (!floor) return -std::numeric_limits<double>::infinity();
  return FromOrderedKey(floor->first);
}

double PerceptionTimeline::LastStart() const {
  return CanonicalTime(std::numeric_limits<double>::infinity());
}

}  // namespace somkb::reason
