// SPDX-License-Identifier: BSD-3-Clause
//
// Recording an opening episode (episode.h) in the knowledge base as KnowRob's
// semantic maps encode articulated parts: the moving part (a Drawer or a
// Door) with its box at the episode's closed time, its container (a
// Cupboard) with properPhysicalParts, the learnt joint and the handle's
// openingTrajectory. A part the map already holds (a front whose box
// overlaps the measured one) is confirmed rather than minted again: the
// learnt joint replaces the joints the map stated for it (an interpretation's
// hypothesis) and its class is corrected (Drawer / Door). A minted container
// gets a box behind the front. The episode also corrects the map's fronts:
// two or more that moved together become one (the largest is the part, the
// others are retracted and their handles become its), and one of which only
// a part moved becomes two (the moved part is a new front with the joint in
// the same container; the rest keeps its identity and its size is corrected).
// Thread safety: RecordEpisode serializes through KnowledgeBase::Record.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "somkb/base/result.h"
#include "somkb/mapping/episode.h"

namespace somkb::reason {
class KnowledgeBase;
}

namespace somkb::mapping {

// Options of RecordEpisode.
struct EpisodeRecordOptions {
  std::string map_iri;           // the part and its container go describedInMap this (empty: none)
  double reuse_iou = 0.3;        // an existing object's box above this IoU is the part
  double drawer_depth_m = 0.40;  // a drawer's depth when the episode did not see it
  double door_thickness_m = 0.02;   // a door's box depth
  double container_depth_m = 0.55;  // a minted container's box depth behind the front
  // Merge: map fronts each this much inside the moved front (share of their
  // area), each covering at least merge_min_share of it and together
  // merge_cover, moved together: they are one.
  double merge_inside = 0.7;
  double merge_min_share = 0.2;
  double merge_cover = 0.6;
  // Split: the moved front lies this much inside one map front (share of its
  // area) that it covers at most split_max_share of, and the rest reaches at
  // least split_min_rest_m past its edge: that front was two.
  double split_inside = 0.7;
  double split_max_share = 0.65;
  double split_min_rest_m = 0.1;
  // Returns an error naming the first bad field.
  Status Validate() const;
};

// What RecordEpisode wrote.
struct EpisodeRecord {
  std::string part_iri;             // the Drawer / Door
  bool reused = false;              // true when part_iri was already in the map (confirmed)
  double reuse_iou = 0.0;           // IoU of the reused object's box with the measured one
  int replaced_joints = 0;          // joints the map stated for the reused part, replaced
  std::string container_iri;        // the Cupboard the part belongs to
  std::string joint_iri;            // HingedJoint / PrismaticJoint; empty for a rigid model
  std::string trajectory_iri;       // the openingTrajectory
  std::string perception_iri;       // the part's box perception at the closed time
  std::vector<std::string> merged;  // map fronts that moved with the part, retracted (merge)
  std::string split_from;  // the map front the part came out of, resized to the rest (split)
};

// What the record did to the map, for people: "confirmed", "new", "merged
// with IRI[, IRI]" (confirmed, the others absorbed) or "split from IRI" (new).
std::string EpisodeRecordVerb(const EpisodeRecord& record);

// Writes the episode in one transaction. FailedPrecondition when the episode
// has no trajectory; InvalidArgument for options out of range.
Result<EpisodeRecord> RecordEpisode(reason::KnowledgeBase& kb,
                                    const EpisodeResult& r,
                                    const EpisodeRecordOptions& options = {});

// One episode folder of a capture, processed (and recorded when a KB is given).
struct EpisodeOutcome {
  std::string dir;
  Status status;                        // why it was not processed or recorded
  std::optional<EpisodeResult> result;  // ProcessEpisode's, when it succeeded
  std::optional<EpisodeRecord> record;  // RecordEpisode's, when recorded
};

// Processes every episode folder of `interactions_dir` (CAPTURE/interactions)
// in name order and records each in `kb` when it is not null. One bad episode
// does not stop the others (its outcome says why); NotFound when the folder
// does not exist. `progress(done, total)` is called after each episode.
Result<std::vector<EpisodeOutcome>> ProcessEpisodes(
    reason::KnowledgeBase* kb,
    const std::string& interactions_dir,
    const EpisodeRecordOptions& options = {},
    const std::function<void(std::size_t done, std::size_t total)>& progress = {});

}  // namespace somkb::mapping
