// SPDX-License-Identifier: BSD-3-Clause
//
// The mapping process of the cognitive map: laser scans feed door detection
// and tracking; crossing a door ends the visit of one place and starts the
// next (a door already joined to a place on that side re-enters it; a new one
// starts a new place unless the visit's objects recognise a known place,
// among the places of the visit's category first, then among all);
// the door crossed is a node of the visit's graph, as in the paper;
// object detections build the visited place's graph and classify it online;
// at the end of a visit the known place is updated (reinforce, decay, add,
// prune) or a new place is added.
//
// Thread safety: one mapper per run.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "somkb/cogmap/concepts.h"
#include "somkb/cogmap/laser_doors.h"
#include "somkb/cogmap/office_sim.h"
#include "somkb/cogmap/place_graph.h"
#include "somkb/cogmap/place_structure.h"

namespace somkb::cogmap {

struct MapperOptions {
  DoorDetectorOptions detector;
  DoorTrackerOptions tracker;
  ClassifierOptions classifier;
  MatchOptions match;
  UpdateOptions update;
  Eigen::Isometry3d mount = DefaultCameraMount();
  double pose_sigma = 0.03;         // m, robot position in the place frame
  double pose_sigma_theta = 0.02;   // rad
  double same_object_chi2 = 11.34;  // 3 dof, 99%: a detection this close is the same object
  double camera_range = 4.5;        // m, objects farther are not expected to be seen
  double camera_half_fov_deg = 30;
  int crossing_min_hits = 2;  // a door hypothesis with fewer sightings is not crossed
  PlaceStructure::Options structure;
};

// What happened in one visit of a place.
struct VisitRecord {
  int place = -1;  // the place it was assigned to
  double t_begin = 0, t_end = 0;
  int door = -1;         // door crossed to enter; -1 for the start
  int topological = -1;  // place the door already led to; -1 none
  std::string category;  // decided category ("" undecided)
  double belief = 0;
  // The same from the objects alone (what the classifier says without the
  // structure; equal to the above when it does not use it).
  std::string category_objects;
  std::string leading;          // the leading category at the end, decided or not
  std::string leading_objects;  // the same from the objects alone
  // The laser structure of the visit at its end (PlaceStructure).
  double width = 0;  // m
  double elongation = 1;
  int doors_sighted = 0;
  StructureBins structure{};
  // After each new object type: the classifier's state.
  struct Step {
    std::string type;             // the object perceived
    std::string leading;          // the leading category
    double belief = 0;            // its belief
    bool decided = false;         // selected (threshold and distinctiveness met)
    std::string leading_objects;  // the leading category from the objects alone
    bool decided_objects = false;
  };
  std::vector<Step> classification;
  Recognition recognition;  // of the visit's graph among the known places
  std::string outcome;      // "new", "re-entered", "recognised"
  double update_us = 0;     // thread CPU time of the place update (or insertion)
  int objects = 0;          // nodes in the visit's graph
};

class CogMapper {
 public:
  // `concepts` may be null (no classification: recognition considers every
  // place); it must outlive the mapper.
  CogMapper(MapperOptions options, const PlaceConcepts* concepts);

  // Scans and detections in time order (a detection uses the latest scan's pose).
  void AddScan(const LaserScan& scan);
  void AddDetection(const ObjectDetection& detection);
  // Ends the last visit.
  void Finish();

  const std::vector<Place>& places() const { return places_; }
  const std::vector<Door>& doors() const { return doors_; }
  const std::vector<VisitRecord>& visits() const { return visits_; }
  const DoorTracker& tracker() const { return tracker_; }
  // Mean robot position over each place's visits (map frame), by place index.
  Eigen::Vector2d PlaceCentre(int place_id) const;
  // Thread CPU time of door detection and tracking, total over all scans.
  double door_detection_us() const { return door_us_; }
  int scans() const { return scans_; }

 private:
  void BeginVisit(const Pose2& reference, int door, int topological);
  void EndVisit();
  Place* FindPlace(int id);
  int CrossedDoor(const Eigen::Vector2d& from, const Eigen::Vector2d& to);

  MapperOptions options_;
  const PlaceConcepts* concepts_;
  DoorTracker tracker_;
  std::vector<Place> places_;
  std::vector<Door> doors_;
  std::vector<VisitRecord> visits_;
  std::vector<std::pair<Eigen::Vector2d, int>> centre_sums_;  // by place id
  Place observed_;                                            // the graph of the current visit
  PlaceClassifier classifier_;
  PlaceStructure structure_;  // of the current visit
  int current_door_side_ = 0;
  bool in_visit_ = false;
  bool have_pose_ = false;
  Pose2 pose_;
  Eigen::Vector2d visit_sum_ = Eigen::Vector2d::Zero();
  std::vector<Pose2> visit_path_;  // robot poses of the current visit (map frame)
  int visit_poses_ = 0;
  int current_place_ = -1;
  int next_place_id_ = 0;
  int next_object_id_ = 1;
  double door_us_ = 0;
  int scans_ = 0;
};

}  // namespace somkb::cogmap
