// SPDX-License-Identifier: BSD-3-Clause
//
// Spatial cognition over the cognitive map: place concepts (occurrence
// statistics of object types per place category, learnt while mapping),
// online place classification one object at a time, place recognition by
// graph matching, and the map update after a visit.
//
// Thread safety: PlaceConcepts is safe to read from several threads once it is
// no longer modified; the classifier is one object per place being explored.
#pragma once

#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "somkb/base/result.h"
#include "somkb/cogmap/place_graph.h"
#include "somkb/cogmap/place_structure.h"

namespace somkb::cogmap {

// Occurrence statistics: how many places of each category were mapped and in
// how many of them each object type was present.
class PlaceConcepts {
 public:
  // Counts one mapped place of `category` holding `types` (each counted once).
  void AddPlace(const std::string& category, const std::set<std::string>& types);

  // P(type | category) by Laplace's rule of succession: (N_obj + 1) / (N_places + 2).
  double Likelihood(const std::string& type, const std::string& category) const;

  // Counts one visit of a place of `category` whose laser structure fell in
  // `bins`, under the category's StructureGroup.
  void AddStructure(const std::string& category, const StructureBins& bins);
  // P(bin | category) of a structural feature by Laplace's rule over its K
  // bins, from the counts of the category's group: (N_bin + 1) / (N_visits + K)
  // (K = 2 is the rule of succession).
  double StructureLikelihood(int feature, int bin, const std::string& category) const;

  std::vector<std::string> Categories() const;  // sorted
  int Places(const std::string& category) const;
  int Occurrences(const std::string& type, const std::string& category) const;
  // Counts of the category's structure group.
  int StructureVisits(const std::string& category) const;
  int StructureCount(int feature, int bin, const std::string& category) const;
  bool empty() const { return places_.empty(); }
  bool has_structure() const { return !visits_.empty(); }

  // Text form: "PLACES <category> <n>" and "OBJECT <category> <type> <n>"
  // lines, and for the structure "VISITS <group> <n>" and "STRUCTURE
  // <group> <feature> <bin> <n>" (group: corridor or room).
  std::string Serialize() const;
  // Reads Serialize()'s form; a bad line gives an error naming `source`:line.
  static Result<PlaceConcepts> Parse(const std::string& text, const std::string& source);

 private:
  std::map<std::string, int> places_;
  std::map<std::string, std::map<std::string, int>> objects_;  // category -> type -> n
  std::map<std::string, int> visits_;                          // structure group -> visits
  // structure group -> (feature, bin) -> visits
  std::map<std::string, std::map<std::pair<int, int>, int>> structure_;
};

// Hypothesis selection: a hypothesis wins when its belief is at least
// `threshold` and ahead of the runner-up by at least `distinctiveness`.
struct SelectionOptions {
  double threshold = 0;
  double distinctiveness = 0;
};

struct ClassifierOptions {
  // Classification weighs distinctiveness most: the winner must be clearly
  // ahead; the threshold only asks it to beat the uniform prior by a factor.
  double threshold_over_prior = 1.5;  // belief >= this x 1 / #categories
  double distinctiveness = 0.3;       // belief margin over the runner-up
  // The prior P(p): the share of mapped places of each category, by
  // Laplace's rule like the likelihoods ((N_p + 1) / (N + #categories)); false:
  // uniform. Offices outnumber kitchens on a floor, and a table seen first
  // should say so.
  bool prior_from_counts = true;
  // Naive Bayes with the place's laser structure (SetStructure) beside the
  // objects when the concepts have structure statistics; false: objects only.
  bool use_structure = true;
};

// Online Bayesian place classification: P(p | o) = P(o | p) P(p) / P(o),
// from the prior (see ClassifierOptions), one perceived object at a time;
// with the structure, P(p | o, s) is proportional to P(p | o) prod_f P(s_f | p)
// (the structural features taken as independent of the objects given p).
class PlaceClassifier {
 public:
  struct Decision {
    bool decided = false;
    std::string category;  // the leading hypothesis, decided or not
    double belief = 0;
    double margin = 0;  // over the runner-up
  };

  // `concepts` must outlive the classifier.
  explicit PlaceClassifier(const PlaceConcepts* concepts, ClassifierOptions options = {});

  // Back to the prior (and no structure).
  void Reset();
  // Folds in one object of `type` perceived with existence belief `existence`:
  // the posterior is the existence-weighted mix of the Bayes update and the
  // prior. A type already seen in this place adds nothing (the concepts count
  // presence per place). Unknown types change nothing.
  void Observe(const std::string& type, double existence);
  // The place's structure so far: replaces the previous one (it is one
  // observation of the place, refined as the laser sees more of it).
  void SetStructure(const StructureBins& bins);
  // The posterior: objects and structure (objects only when the options or
  // the concepts leave the structure out, or none was set).
  const std::map<std::string, double>& beliefs() const { return beliefs_; }
  // The posterior from the objects alone.
  const std::map<std::string, double>& object_beliefs() const { return object_beliefs_; }
  bool uses_structure() const { return have_structure_; }
  Decision Decide() const;
  Decision DecideObjectsOnly() const;

 private:
  void Combine();
  Decision DecideOn(const std::map<std::string, double>& beliefs) const;

  const PlaceConcepts* concepts_;
  ClassifierOptions options_;
  std::map<std::string, double> object_beliefs_;
  std::map<std::string, double> beliefs_;
  bool have_structure_ = false;
  StructureBins structure_{};
  std::set<std::string> seen_;
};

struct MatchOptions {
  double gate_sigma = 3.0;       // relation residuals within this many sigmas agree
  double relation_floor = 0.05;  // m, added in quadrature to each relation's sigma
  int min_matches = 3;           // fewer node matches never recognise a place
  // Recognition weighs the threshold most: the aim is the largest common set
  // of identically configured objects. The evidence is the score, plus
  // anchor_bonus when the matched nodes also agree in the place frame itself
  // (the fit is the identity within frame_sigma_*, gate_sigma of them): the
  // frame sits at a door end, so that is the same place entered through the
  // same door, its objects at the same distances and angles from the door.
  // A match that only agrees up to a rotation needs the higher score.
  double threshold = 0.7;         // on the evidence
  double distinctiveness = 0.15;  // evidence margin over the runner-up
  double anchor_bonus = 0.25;
  double frame_sigma_xy = 0.03;     // m, a door end as the laser finds it
  double frame_sigma_theta = 0.01;  // rad, the door's direction
};

// The largest set of node correspondences between two place graphs whose
// relations agree (a maximum clique of the consistency graph).
struct PlaceMatch {
  int place = -1;  // id of the known place
  int matches = 0;
  double score = 0;                        // matches / max(#known, #observed)
  std::vector<std::pair<int, int>> pairs;  // (observed object index, known object index)
  // The planar rigid fit of the matched nodes (observed -> known frame): its
  // offset (m) and rotation (rad). Place frames sit at the door end met
  // first, so the same place entered through the same door has both near 0.
  double frame_offset = 0;
  double frame_rotation = 0;
  bool anchored = false;  // the fit is the identity within the frame's uncertainty
  double evidence = 0;    // score (+ anchor_bonus when anchored): what recognition ranks by
};

// Matches `observed` against `known`: nodes pair when their types are equal;
// two pairs are consistent when the distance and height difference between
// the objects agree within the gate; the clique is then fitted rigidly in the
// plane and pairs off by more than the gate are dropped (mirror layouts).
PlaceMatch MatchPlaces(const Place& observed, const Place& known, const MatchOptions& options);

struct Recognition {
  bool recognised = false;
  PlaceMatch best;
  double margin = 0;                   // best evidence minus the runner-up's
  std::vector<PlaceMatch> candidates;  // every place considered, best first
};

// Recognises `observed` among `places` of `category` ("" : every place),
// skipping the place whose id is `exclude` (the observed place itself).
Recognition RecognisePlace(const Place& observed,
                           const std::vector<Place>& places,
                           const std::string& category,
                           const MatchOptions& options,
                           int exclude = -1);

struct UpdateOptions {
  double reinforce = 0.5;      // e += reinforce * (1 - e) for a node seen again
  double decay = 0.5;          // e *= decay for a node not seen (gradual forgetting)
  bool remove_unseen = false;  // true: drop unseen nodes at once (the paper's option a)
  double prune_below = 0.2;    // nodes whose belief falls below this are removed
};

struct UpdateStats {
  int reinforced = 0;
  int decayed = 0;
  int added = 0;
  int pruned = 0;
};

// Updates `known` after a visit whose graph is `observed` and whose node
// correspondences are `match.pairs`: the observed frame is aligned to the
// known one on the matched nodes (planar rigid fit; identity below 2 pairs);
// matched nodes are fused (information form) and reinforced, unmatched known
// nodes decay, unmatched observed nodes are added, weak nodes are pruned and
// the relations rebuilt. Node ids for added nodes come from `*next_object_id`.
// `expected` (by known object index; null: all) says which known nodes the
// visit should have seen: only those decay when unmatched.
UpdateStats UpdatePlace(Place& known,
                        const Place& observed,
                        const PlaceMatch& match,
                        const UpdateOptions& options,
                        int* next_object_id,
                        const std::vector<bool>* expected = nullptr);

// Fuses a new estimate of the same object into `node` (information form) and
// reinforces its existence belief.
void FuseObservation(ObjectNode& node,
                     const Eigen::Vector3d& position,
                     const Eigen::Matrix3d& covariance,
                     double existence,
                     double reinforce);

}  // namespace somkb::cogmap
