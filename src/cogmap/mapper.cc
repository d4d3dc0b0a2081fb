// SPDX-License-Identifier: BSD-3-Clause
//
// The mapping process: scans -> doors -> places; detections -> place graphs.
#include "somkb/cogmap/mapper.h"

#include <time.h>

#include <cmath>
#include <numbers>

namespace somkb::cogmap {
namespace {

const PlaceConcepts& NoConcepts() {
  static const PlaceConcepts empty;
  return empty;
}

bool SegmentsCross(const Eigen::Vector2d& p,
                   const Eigen::Vector2d& p2,
                   const Eigen::Vector2d& q,
                   const Eigen::Vector2d& q2) {
  auto cross = [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() * b.y() - a.y() * b.x();
  };
  const Eigen::Vector2d r = p2 - p, s = q2 - q;
  const double den = cross(r, s);
  if (std::abs(den) < 1e-12) return false;
  const double t = cross(q - p, s) / den, u = cross(q - p, r) / den;
  return t >= 0 && t <= 1 && u >= 0 && u <= 1;
}

// Re-expresses a place graph given in frame `from` in frame `to` (both map poses).
Place Reframe(const Place& place, const Pose2& from, const Pose2& to) {
  const Pose2 rel = from.RelativeTo(to);  // `from` seen in `to`
  const double c = std::cos(rel.theta), s = std::sin(rel.theta);
  Eigen::Matrix3d R;
  R << c, -s, 0, s, c, 0, 0, 0, 1;
  Place out = place;
  for (ObjectNode& o : out.objects) {
    o.position = R * o.position + Eigen::Vector3d(rel.x, rel.y, 0);
    o.covariance = R * o.covariance * R.transpose();
  }
  out.reference = to;
  out.RebuildRelations();
  return out;
}

// The calling thread's CPU time in microseconds: what a step costs, without
// the time the thread waited for a core (the figures run on shared machines).
double CpuMicros() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return t.tv_sec * 1e6 + t.tv_nsec * 1e-3;
}

}  // namespace

CogMapper::CogMapper(MapperOptions options, const PlaceConcepts* concepts)
    : options_(std::move(options)),
      concepts_(concepts != nullptr ? concepts : &NoConcepts()),
      tracker_(options_.tracker),
      classifier_(concepts_, options_.classifier),
      structure_(options_.structure) {}

Place* CogMapper::FindPlace(int id) {
  for (Place& p : places_) {
    if (p.id == id) return &p;
  }
  return nullptr;
}

Eigen::Vector2d CogMapper::PlaceCentre(int place_id) const {
  if (place_id < 0 || place_id >= static_cast<int>(centre_sums_.size()) ||
      centre_sums_[place_id].second == 0) {
    return Eigen::Vector2d::Zero();
  }
  return centre_sums_[place_id].first / centre_sums_[place_id].second;
}

int CogMapper::CrossedDoor(const Eigen::Vector2d& from, const Eigen::Vector2d& to) {
  for (size_t i = 0; i < doors_.size(); ++i) {
    if (SegmentsCross(from, to, doors_[i].a, doors_[i].b)) return static_cast<int>(i);
  }
  for (const DoorTrack& t : tracker_.tracks()) {
    if (t.hits < options_.crossing_min_hits || !SegmentsCross(from, to, t.a, t.b)) continue;
    bool known = false;
    for (const Door& d : doors_) known = known || (d.Centre() - t.Centre()).norm() < 0.5;
    if (known) continue;
    Door d;
    d.id = static_cast<int>(doors_.size()) + 1;
    d.a = t.a;
    d.b = t.b;
    d.width = t.width;
    doors_.push_back(d);
    return static_cast<int>(doors_.size()) - 1;
  }
  return -1;
}

void CogMapper::AddScan(const LaserScan& scan) {
  ++scans_;
  const double t0 = CpuMicros();
  tracker_.Update(scan, DetectDoors(scan, options_.detector));
  door_us_ += CpuMicros() - t0;
  const Pose2 previous = pose_;
  pose_ = scan.pose;
  if (!have_pose_) {
    have_pose_ = true;
    BeginVisit(pose_, -1, -1);
  } else {
    const Eigen::Vector2d from(previous.x, previous.y), to(pose_.x, pose_.y);
    const int di = CrossedDoor(from, to);
    if (di >= 0) {
      EndVisit();
      Door& d = doors_[di];
      const int side_to = d.SideOf(to);
      if (d.places[1 - side_to] < 0 && current_place_ >= 0) {
        d.places[1 - side_to] = current_place_;
        if (Place* p = FindPlace(current_place_)) p->doors.push_back(d.id);
      }
      current_door_side_ = side_to;
      BeginVisit(PlaceReferenceAtDoor(d.a, d.b, to - from), di, d.places[side_to]);
    }
  }
  structure_.AddScan(scan, tracker_.tracks());
  visit_sum_ += Eigen::Vector2d(pose_.x, pose_.y);
  visit_path_.push_back(pose_);
  ++visit_poses_;
  if (visits_.back().t_end < 0) visits_.back().t_begin = scan.timestamp;
  visits_.back().t_end = scan.timestamp;
}

void CogMapper::BeginVisit(const Pose2& reference, int door, int topological) {
  observed_ = Place{};
  observed_.reference = reference;
  classifier_.Reset();
  structure_.Reset();
  VisitRecord v;
  v.door = door;
  v.topological = topological;
  v.t_begin = v.t_end = -1;  // set by the first scan of the visit
  visits_.push_back(v);
  visit_sum_.setZero();
  visit_poses_ = 0;
  visit_path_.clear();
  in_visit_ = true;
  if (door >= 0) {
    // The paper counts the door among the objects of a place: it is a node of
    // the graph (fixed, so it anchors recognition) and evidence for the class.
    const Door& d = doors_[door];
    const Pose2 c = Pose2{d.Centre().x(), d.Centre().y(), 0}.RelativeTo(reference);
    ObjectNode n;
    n.id = next_object_id_++;
    n.type = "door";
    n.position = Eigen::Vector3d(c.x, c.y, 1.0);
    n.covariance = Eigen::Vector3d(0.05 * 0.05, 0.05 * 0.05, 0.1 * 0.1).asDiagonal();
    n.existence = 1.0;
    n.observations = 1;
    observed_.objects.push_back(n);
    classifier_.Observe("door", 1.0);
  }
}

void CogMapper::AddDetection(const ObjectDetection& det) {
  if (!in_visit_) return;
  const Pose2 robot = pose_.RelativeTo(observed_.reference);
  const Eigen::Matrix3d P1 = Eigen::Vector3d(options_.pose_sigma * options_.pose_sigma,
                                             options_.pose_sigma * options_.pose_sigma,
                                             options_.pose_sigma_theta * options_.pose_sigma_theta)
                                 .asDiagonal();
  const ObjectEstimate e =
      ObjectFromMeasurement(robot, P1, options_.mount, det.p_camera, det.covariance);
  int best = -1;
  double best_d2 = options_.same_object_chi2;
  for (size_t i = 0; i < observed_.objects.size(); ++i) {
    const ObjectNode& n = observed_.objects[i];
    if (n.type != det.type) continue;
    const Eigen::Vector3d r = e.position - n.position;
    const double d2 = r.dot((e.covariance + n.covariance).ldlt().solve(r));
    if (d2 < best_d2) {
      best_d2 = d2;
      best = static_cast<int>(i);
    }
  }
  if (best >= 0) {
    FuseObservation(observed_.objects[best], e.position, e.covariance, det.existence,
                    options_.update.reinforce);
    return;
  }
  ObjectNode n;
  n.id = next_object_id_++;
  n.type = det.type;
  n.position = e.position;
  n.covariance = e.covariance;
  n.existence = det.existence;
  n.observations = 1;
  observed_.objects.push_back(n);
  const bool had = classifier_.beliefs().empty();
  classifier_.Observe(det.type, det.existence);
  if (!had) {
    // The structure as the laser has seen the place so far.
    if (structure_.scans() > 0) classifier_.SetStructure(structure_.Bins(tracker_.tracks()));
    const PlaceClassifier::Decision d = classifier_.Decide();
    const PlaceClassifier::Decision o = classifier_.DecideObjectsOnly();
    visits_.back().classification.push_back(
        {det.type, d.category, d.belief, d.decided, o.category, o.decided});
  }
}

void CogMapper::EndVisit() {
  if (!in_visit_) return;
  in_visit_ = false;
  VisitRecord& v = visits_.back();
  const double t0 = CpuMicros();
  observed_.RebuildRelations();
  v.objects = static_cast<int>(observed_.objects.size());
  v.width = structure_.Width();
  v.elongation = structure_.Elongation();
  v.doors_sighted = structure_.Doors(tracker_.tracks());
  v.structure = structure_.Bins(tracker_.tracks());
  if (structure_.scans() > 0) classifier_.SetStructure(v.structure);
  const PlaceClassifier::Decision d = classifier_.Decide();
  if (d.decided) {
    v.category = d.category;
    v.belief = d.belief;
  }
  v.leading = d.category;
  const PlaceClassifier::Decision o = classifier_.DecideObjectsOnly();
  if (o.decided) v.category_objects = o.category;
  v.leading_objects = o.category;
  if (static_cast<int>(observed_.objects.size()) >= options_.match.min_matches) {
    v.recognition = RecognisePlace(observed_, places_, v.category, options_.match);
    if (!v.recognition.recognised && !v.category.empty()) {
      // A misclassified place would never be recognised: try every place.
      v.recognition = RecognisePlace(observed_, places_, "", options_.match);
    }
  }
  int target = v.topological;
  v.outcome = "re-entered";
  if (target < 0 && v.recognition.recognised) {
    target = v.recognition.best.place;
    v.outcome = "recognised";
  }
  if (target < 0) {
    Place p = observed_;
    p.id = next_place_id_++;
    p.category = v.category;
    p.category_belief = v.belief;
    p.category_beliefs = classifier_.beliefs();
    p.visits = 1;
    places_.push_back(std::move(p));
    target = places_.back().id;
    v.outcome = "new";
  } else if (Place* known = FindPlace(target)) {
    const Place seen = Reframe(observed_, observed_.reference, known->reference);
    // The known nodes this visit's camera could have seen: within range and
    // field of view of a pose of the visit.
    std::vector<bool> expected(known->objects.size(), false);
    for (size_t j = 0; j < known->objects.size(); ++j) {
      const Eigen::Vector2d w = known->reference.Apply(known->objects[j].position.head<2>());
      for (const auto& pose : visit_path_) {
        const Eigen::Vector2d v2 = w - Eigen::Vector2d(pose.x, pose.y);
        if (v2.norm() > options_.camera_range || v2.norm() < 0.5) continue;
        if (std::abs(WrapAngle(std::atan2(v2.y(), v2.x()) - pose.theta)) <
            options_.camera_half_fov_deg * std::numbers::pi / 180) {
          expected[j] = true;
          break;
        }
      }
    }
    const PlaceMatch m = MatchPlaces(seen, *known, options_.match);
    UpdatePlace(*known, seen, m, options_.update, &next_object_id_, &expected);
    if (known->category.empty() && !v.category.empty()) {
      known->category = v.category;
      known->category_belief = v.belief;
    }
    if (!v.category.empty()) known->category_beliefs = classifier_.beliefs();
  }
  if (v.door >= 0 && doors_[v.door].places[current_door_side_] < 0) {
    doors_[v.door].places[current_door_side_] = target;
    if (Place* p = FindPlace(target)) p->doors.push_back(doors_[v.door].id);
  }
  v.place = target;
  v.update_us = CpuMicros() - t0;
  current_place_ = target;
  if (static_cast<int>(centre_sums_.size()) <= target) {
    centre_sums_.resize(target + 1, {Eigen::Vector2d::Zero(), 0});
  }
  centre_sums_[target].first += visit_sum_;
  centre_sums_[target].second += visit_poses_;
  visit_path_.clear();
}

void CogMapper::Finish() { EndVisit(); }

}  // namespace somkb::cogmap
