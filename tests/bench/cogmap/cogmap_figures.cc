// SPDX-License-Identifier: BSD-3-Clause
//
// Figures of issue 19 (the object-based cognitive map), printed, never asserted:
//   1. the paper's experiment on a simulated five-room run: classification
//      after each object of the paper's two sequences beside the paper's
//      beliefs (office 0.74, corridor 0.83), and the recognition of the
//      revisited office SV after two of its objects moved (paper 0.60);
//   2. over N simulated floors (default 20): category right after three
//      object types (with the confusions, and beside a classifier that knows
//      the simulator's true occurrence probabilities: what the objects
//      allow), recognition of revisited rooms, false matches, place update
//      time, door recall / false doors / time per scan (paper 14/15, 3 false);
//   2b. the map recorded in a KB: place_category/3 through the query path;
//   3. doors found in each shared CARMEN log, and those kept as one door
//      over several passes.
// Usage: cogmap_figures [--floors N] [--first-seed S] [--no-real] [--verbose]
//                       [--uniform-prior] [--objects-only] [--structure]
//                       [--structure-floors N]
// --verbose prints each classification error, missed or false recognition
// and each door of the real logs; --uniform-prior starts the classifier from
// a uniform prior instead of the place counts (the earlier behaviour);
// --objects-only runs the mapper without the laser structure (the figures
// then show the objects-only classifier in both columns); --structure prints
// the spread of the training visits' structural features per category;
// --structure-floors maps fewer training floors (default 10; the smoke test).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "somkb/cogmap/carmen_log.h"
#include "somkb/cogmap/concept_learning.h"
#if SOMKB_FIGURES_HAVE_KB
#include <time.h>

#include "somkb/cogmap/cogmap_kb.h"
#include "somkb/som/vocabulary.h"
#endif
#include "somkb/cogmap/mapper.h"
#include "somkb/cogmap/office_sim.h"

namespace cm = somkb::cogmap;

namespace {

bool g_verbose = false;        // --verbose: print each missed or wrong recognition
unsigned g_first_seed = 1;     // --first-seed: floors first_seed .. first_seed + N - 1
bool g_uniform_prior = false;  // --uniform-prior: the classifier starts from a uniform prior
bool g_objects_only = false;   // --objects-only: no laser structure in the classifier
bool g_structure = false;      // --structure: print the training visits' features
int g_structure_floors = 10;   // --structure-floors: training floors mapped for the structure

cm::MapperOptions Options() {
  cm::MapperOptions o;
  o.classifier.prior_from_counts = !g_uniform_prior;
  o.classifier.use_structure = !g_objects_only;
  return o;
}

// The concepts of the floors' figures: 10 labelled training floors far from
// any test seed, mapped (objects from the truth, structure from the mapper).
const cm::PlaceConcepts& TrainedConcepts() {
  static std::vector<cm::StructureSample> samples;
  static const cm::PlaceConcepts concepts =
      cm::LearnConceptsWhileMapping(1000000, 10, g_structure_floors, cm::MapperOptions{}, &samples);
  if (g_structure && !samples.empty()) {
    std::printf("training visits' structure (the walls their scans hit), per category:\n");
    std::map<std::string, std::vector<const cm::StructureSample*>> by;
    for (const cm::StructureSample& s : samples) by[s.category].push_back(&s);
    for (const auto& [c, v] : by) {
      std::vector<double> a, e, d;
      for (const cm::StructureSample* s : v) {
        a.push_back(s->width);
        e.push_back(s->elongation);
        d.push_back(s->doors);
      }
      auto q = [](std::vector<double> x, double f) {
        std::sort(x.begin(), x.end());
        return x[static_cast<size_t>(f * (x.size() - 1))];
      };
      std::printf(
          "  %-12s %3zu visits: width %.1f/%.1f/%.1f m, elongation %.2f/%.2f/%.2f, doors "
          "%.0f/%.0f/%.0f (5%%/median/95%%)\n",
          c.c_str(), v.size(), q(a, 0.05), q(a, 0.5), q(a, 0.95), q(e, 0.05), q(e, 0.5), q(e, 0.95),
          q(d, 0.05), q(d, 0.5), q(d, 0.95));
      std::printf("  %-12s counts per bin of its group (%s):", "", cm::StructureGroup(c).c_str());
      for (int f = 0; f < cm::kStructureFeatures; ++f) {
        std::printf(" %s", cm::StructureFeatureName(f));
        for (int b = 0; b < cm::StructureBinCount(f); ++b) {
          std::printf(" %d", concepts.StructureCount(f, b, c));
        }
      }
      std::printf("\n");
    }
    samples.clear();
  }
  return concepts;
}

void Drive(const cm::SimRun& run, cm::CogMapper* mapper) {
  size_t k = 0;
  for (const cm::LaserScan& s : run.scans) {
    mapper->AddScan(s);
    while (k < run.detections.size() && run.detections[k].timestamp <= s.timestamp + 1e-9) {
      mapper->AddDetection(run.detections[k++]);
    }
  }
  mapper->Finish();
}

// The simulator's visit that overlaps the mapper's visit most.
int TruthVisit(const cm::SimRun& run, const cm::VisitRecord& v) {
  return cm::MostOverlappingVisit(run, v.t_begin, v.t_end);
}

// Truth place index of a mapped place: the room holding its mean position.
int TruthPlace(const cm::OfficeFloor& f, const cm::CogMapper& m, int place_id) {
  const Eigen::Vector2d c = m.PlaceCentre(place_id);
  for (size_t i = 1; i < f.places.size(); ++i) {
    if (c.x() > f.places[i].min.x() && c.x() < f.places[i].max.x() && c.y() > f.places[i].min.y() &&
        c.y() < f.places[i].max.y()) {
      return static_cast<int>(i);
    }
  }
  return 0;
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// The category a naive Bayes classifier that knows the simulator's truth (its
// occurrence table and category shares) would lead with after `types`.
std::string OracleCategory(const std::vector<std::string>& types) {
  std::string best;
  double best_p = -1;
  for (const auto& [category, share] : cm::SimRoomCategoryShare()) {
    double p = share;
    const auto& occ = cm::SimOccurrence().at(category);
    for (const std::string& t : types) {
      auto it = occ.find(t);
      p *= it == occ.end() ? 0.0 : it->second;
    }
    if (p > best_p) {
      best_p = p;
      best = category;
    }
  }
  return best;
}

// The Bayes classifier of the simulator's generative model for the evidence
// "the first three distinct types seen are T": rooms drawn as
// MakeOfficeFloor draws them (occurrence table, then the fill-up to five
// objects, which the table alone does not show), the order of first sight
// taken as uniform over the room's types, so P(T | c) = E_S[ [T in S] /
// C(|S|, 3) ]; estimated over many floors (seeds far from the test seeds).
class GenerativeOracle {
 public:
  GenerativeOracle() {
    for (unsigned seed = 3000000; seed < 3000000 + 4000; ++seed) {
      const cm::OfficeFloor f = cm::MakeOfficeFloor(seed, 0);
      for (size_t pi = 1; pi < f.places.size(); ++pi) {
        std::set<std::string> types;
        for (const cm::SimObject& o : f.objects) {
          if (o.place == static_cast<int>(pi)) types.insert(o.type);
        }
        rooms_[f.places[pi].category].push_back(types);
      }
    }
  }
  std::string Category(const std::vector<std::string>& first) const {
    std::string best;
    double best_p = -1;
    for (const auto& [c, rooms] : rooms_) {
      double sum = 0;
      for (const std::set<std::string>& s : rooms) {
        bool all = true;
        for (const std::string& t : first) all = all && s.count(t);
        if (!all) continue;
        const double n = static_cast<double>(s.size());
        sum += 6.0 / (n * (n - 1) * (n - 2));
      }
      // The share of rooms of c times P(T | c): proportional to the joint.
      const double p = sum / total();
      if (p > best_p) {
        best_p = p;
        best = c;
      }
    }
    return best;
  }

 private:
  double total() const {
    double n = 0;
    for (const auto& [c, r] : rooms_) n += static_cast<double>(r.size());
    return n;
  }
  std::map<std::string, std::vector<std::set<std::string>>> rooms_;
};

void PaperExperiment() {
  std::printf("== 1. The paper's experiment on a simulated five-room run ==\n");
  const cm::OfficeFloor floor = cm::MakePaperFloor();
  cm::SimOptions o;
  o.seed = 2007;
  o.novel_rooms = 0;
  // Mapping: one pass, places labelled with their true category (the teacher),
  // their mapped object types counted into the concepts.
  o.second_pass = false;
  const cm::SimRun mapping = cm::SimulateRun(floor, o);
  cm::CogMapper mapper(cm::MapperOptions{}, nullptr);
  Drive(mapping, &mapper);
  cm::PlaceConcepts concepts;
  for (const cm::Place& p : mapper.places()) {
    std::set<std::string> types;
    for (const cm::ObjectNode& n : p.objects) types.insert(n.type);
    if (!p.doors.empty()) types.insert("door");
    concepts.AddPlace(floor.places[TruthPlace(floor, mapper, p.id)].category, types);
  }
  std::printf("mapped %zu places, %zu doors; concepts from them:", mapper.places().size(),
              mapper.doors().size());
  for (const std::string& c : concepts.Categories()) {
    std::printf(" %s x%d", c.c_str(), concepts.Places(c));
  }
  std::printf("\n");
  struct Sequence {
    const char* name;
    std::vector<std::string> objects;
    const char* expected;
    double paper;
    int paper_after;
  };
  const std::vector<Sequence> sequences = {
      {"SV revisited",
       {"shelf", "copier", "carton", "table", "logitech", "cartridge"},
       "office",
       0.74,
       2},
      {"corridor revisited",
       {"door", "book", "cartridge", "elrob", "mug", "tea"},
       "corridor",
       0.83,
       6}};
  for (const Sequence& s : sequences) {
    cm::PlaceClassifier cls(&concepts, Options().classifier);
    std::printf("%s (paper: %s, belief %.2f after %d objects):\n", s.name, s.expected, s.paper,
                s.paper_after);
    for (size_t k = 0; k < s.objects.size(); ++k) {
      cls.Observe(s.objects[k], 1.0);
      const cm::PlaceClassifier::Decision d = cls.Decide();
      std::printf("  after %zu (%-9s) P(%s) = %.2f  leading %s %.2f%s\n", k + 1,
                  s.objects[k].c_str(), s.expected, cls.beliefs().at(s.expected),
                  d.category.c_str(), d.belief, d.decided ? "  [classified]" : "");
    }
  }
  // Recognition: the full run, second pass with two objects of each room moved.
  o.second_pass = true;
  const cm::SimRun run = cm::SimulateRun(floor, o);
  cm::CogMapper mapper2(Options(), &concepts);
  Drive(run, &mapper2);
  for (const cm::VisitRecord& v : mapper2.visits()) {
    const int tv = TruthVisit(run, v);
    if (tv < 0 || run.visits[tv].first || floor.places[run.visits[tv].place].id != "SV") continue;
    std::printf(
        "SV revisited after 2 objects moved: classified %s %.2f; recognised %s as P%d "
        "with %d of %d nodes matched, score %.2f (paper: SV, 0.60), %s, evidence %.2f, "
        "margin %.2f\n",
        v.category.empty() ? "(undecided)" : v.category.c_str(), v.belief,
        v.recognition.recognised ? "yes" : "no", v.recognition.best.place,
        v.recognition.best.matches, v.objects, v.recognition.best.score,
        v.recognition.best.anchored ? "in the same door-anchored frame" : "up to a rotation",
        v.recognition.best.evidence, v.recognition.margin);
  }
}

void Floors(int n) {
  std::printf(
      "\n== 2. %d simulated floors (seeds %u..%u; concepts from 10 labelled training "
      "floors) ==\n",
      n, g_first_seed, g_first_seed + n - 1);
  const cm::PlaceConcepts& concepts = TrainedConcepts();
  const GenerativeOracle generative;
  int cat_total = 0, cat_right = 0, cat_decided = 0, cat_decided_right = 0;
  int node_total = 0, node_right = 0, oracle_right = 0, generative_right = 0;
  int obj_right = 0, obj_decided = 0, obj_decided_right = 0, as_corridor = 0, obj_as_corridor = 0;
  int cor3_total = 0, cor3_right = 0, cor3_obj_right = 0;
  int end_obj_right = 0, corridor_obj_right = 0, corridor_leading = 0, corridor_obj_leading = 0;
  std::map<std::string, std::map<std::string, int>> confusion;  // truth -> leading -> n
  int end_total = 0, end_decided = 0, end_right = 0;
  int corridor_total = 0, corridor_right = 0;
  int rec_total = 0, rec_right = 0, false_match = 0, novel_visits = 0;
  int doors_total = 0, doors_found = 0, false_doors = 0;
  double door_us = 0;
  long scans = 0;
  std::vector<double> update_us, classify_ns;
  for (int seed = static_cast<int>(g_first_seed); seed < static_cast<int>(g_first_seed) + n;
       ++seed) {
    const cm::OfficeFloor floor = cm::MakeOfficeFloor(seed, 0);
    cm::SimOptions o;
    o.seed = seed;
    const cm::SimRun run = cm::SimulateRun(floor, o);
    cm::CogMapper mapper(Options(), &concepts);
    Drive(run, &mapper);
    scans += mapper.scans();
    door_us += mapper.door_detection_us();
    // Truth room -> mapped place, from the first-pass visits.
    std::map<int, int> place_of_room;
    for (const cm::VisitRecord& v : mapper.visits()) {
      const int tv = TruthVisit(run, v);
      if (tv < 0) continue;
      const cm::SimVisit& t = run.visits[tv];
      update_us.push_back(v.update_us);
      if (t.place != 0 && v.classification.size() >= 3) {
        ++node_total;
        node_right += v.classification[2].leading == floor.places[t.place].category;
      }
      // The third distinct object type perceived (the door crossed is evidence
      // before them; a second chair adds nothing to presence statistics).
      std::vector<std::string> first_types;
      const cm::VisitRecord::Step* third = nullptr;
      for (const cm::VisitRecord::Step& step : v.classification) {
        if (std::find(first_types.begin(), first_types.end(), step.type) != first_types.end()) {
          continue;
        }
        first_types.push_back(step.type);
        if (first_types.size() == 3) {
          third = &step;
          break;
        }
      }
      if (t.place == 0 && third != nullptr) {
        ++cor3_total;
        cor3_right += third->leading == "corridor";
        cor3_obj_right += third->leading_objects == "corridor";
      }
      if (t.place != 0 && third != nullptr) {
        const std::string& truth = floor.places[t.place].category;
        ++cat_total;
        const bool right = third->leading == truth;
        cat_right += right;
        cat_decided += third->decided;
        cat_decided_right += third->decided && right;
        as_corridor += third->leading == "corridor";
        obj_right += third->leading_objects == truth;
        obj_decided += third->decided_objects;
        obj_decided_right += third->decided_objects && third->leading_objects == truth;
        obj_as_corridor += third->leading_objects == "corridor";
        ++confusion[truth][third->leading];
        const std::string oracle = OracleCategory(first_types);
        oracle_right += oracle == truth;
        generative_right += generative.Category(first_types) == truth;
        if (g_verbose && !right) {
          std::printf("  seed %d room %s (%s) after %s, %s, %s: leading %s %.2f%s (oracle %s)\n",
                      seed, floor.places[t.place].id.c_str(), truth.c_str(), first_types[0].c_str(),
                      first_types[1].c_str(), first_types[2].c_str(), third->leading.c_str(),
                      third->belief, third->decided ? " [selected]" : "", oracle.c_str());
        }
      }
      if (t.place == 0) {
        ++corridor_total;
        corridor_right += v.category == "corridor";
        corridor_obj_right += v.category_objects == "corridor";
        corridor_leading += v.leading == "corridor";
        corridor_obj_leading += v.leading_objects == "corridor";
      }
      if (t.place != 0) {
        ++end_total;
        end_decided += !v.category.empty();
        end_right += v.category == floor.places[t.place].category;
        end_obj_right += v.category_objects == floor.places[t.place].category;
      }
      if (t.place == 0) continue;
      if (t.first) {
        place_of_room[t.place] = v.place;
        ++novel_visits;
        // A place seen for the first time matched to a known one: a false match
        // (it merges two rooms), whichever pass it happens on.
        if (v.recognition.recognised) {
          ++false_match;
          if (g_verbose) {
            std::printf(
                "  seed %d room %s (%s) first seen, visit %d nodes: falsely matched P%d with "
                "%d matches, score %.2f, margin %.2f\n",
                seed, floor.places[t.place].id.c_str(), floor.places[t.place].category.c_str(),
                v.objects, v.recognition.best.place, v.recognition.best.matches,
                v.recognition.best.score, v.recognition.margin);
          }
        }
        continue;
      }
      ++rec_total;
      if (g_verbose &&
          (!v.recognition.recognised || v.recognition.best.place != place_of_room[t.place])) {
        const cm::Place* known = nullptr;
        for (const cm::Place& p : mapper.places()) {
          if (p.id == place_of_room[t.place]) known = &p;
        }
        int truth_objects = 1;  // the door
        for (const cm::SimObject& ob : floor.objects) truth_objects += ob.place == t.place;
        std::string known_types;
        if (known) {
          for (const cm::ObjectNode& node : known->objects) known_types += " " + node.type;
        }
        std::printf("    truth %d nodes; known at the end of the run:%s\n", truth_objects,
                    known_types.c_str());
        std::printf(
            "  seed %d room %s (%s): classified '%s', visit %d nodes, known P%d with %zu "
            "nodes ('%s'); best P%d %d matches score %.2f evidence %.2f margin %.2f, %s\n",
            seed, floor.places[t.place].id.c_str(), floor.places[t.place].category.c_str(),
            v.category.c_str(), v.objects, place_of_room[t.place],
            known ? known->objects.size() : 0, known ? known->category.c_str() : "?",
            v.recognition.best.place, v.recognition.best.matches, v.recognition.best.score,
            v.recognition.best.evidence, v.recognition.margin, v.outcome.c_str());
      }
      if (v.recognition.recognised) {
        if (v.recognition.best.place == place_of_room[t.place]) {
          ++rec_right;
        } else {
          ++false_match;
          if (g_verbose) {
            std::printf("  seed %d room %s revisited: matched the wrong place P%d (score %.2f)\n",
                        seed, floor.places[t.place].id.c_str(), v.recognition.best.place,
                        v.recognition.best.score);
          }
        }
      }
    }
    for (const cm::SimDoor& d : floor.doors) {
      ++doors_total;
      const Eigen::Vector2d c = 0.5 * (d.a + d.b);
      bool found = false;
      for (const cm::DoorTrack& t : mapper.tracker().Confirmed()) {
        found = found || (t.Centre() - c).norm() < 0.3;
      }
      doors_found += found;
    }
    for (const cm::DoorTrack& t : mapper.tracker().Confirmed()) {
      bool real = false;
      for (const cm::SimDoor& d : floor.doors) {
        real = real || (t.Centre() - 0.5 * (d.a + d.b)).norm() < 0.5;
      }
      false_doors += !real;
    }
  }
  // Classification cost per object (what place_category/3 would pay on top of
  // the KB lookup).
  {
    cm::PlaceClassifier cls(&concepts);
    const std::vector<std::string> seq = {"door", "shelf", "copier", "table", "mug", "book"};
    const int reps = 20000;
    const auto t0 = std::chrono::steady_clock::now();
    for (int r = 0; r < reps; ++r) {
      cls.Reset();
      for (const std::string& t : seq) cls.Observe(t, 0.9);
      if (cls.Decide().belief < 0) std::printf("?");
    }
    classify_ns.push_back(
        std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count() /
        (reps * seq.size()));
  }
  auto pct = [](int a, int b) { return 100.0 * a / std::max(1, b); };
  std::printf(
      "category after 3 object types (rooms, %d visits; goal >= 95%%), leading hypothesis right:\n"
      "  objects only:             %d = %5.1f%% (selected in %d = %.1f%%, right in %d = %.1f%% of "
      "them; led as corridor %d)\n"
      "  objects + structure:      %d = %5.1f%% (selected in %d = %.1f%%, right in %d = %.1f%% of "
      "them; led as corridor %d)%s\n"
      "  oracle, the simulator's occurrence table and room shares (knows it is a room): "
      "%d = %.1f%%\n"
      "  oracle, the simulator's generative model (fill-up to five objects; first-sight order "
      "uniform; knows it is a room): %d = %.1f%%\n",
      cat_total, obj_right, pct(obj_right, cat_total), obj_decided, pct(obj_decided, cat_total),
      obj_decided_right, pct(obj_decided_right, obj_decided), obj_as_corridor, cat_right,
      pct(cat_right, cat_total), cat_decided, pct(cat_decided, cat_total), cat_decided_right,
      pct(cat_decided_right, cat_decided), as_corridor,
      g_objects_only ? " [--objects-only: structure off]" : "", oracle_right,
      pct(oracle_right, cat_total), generative_right, pct(generative_right, cat_total));
  std::printf(
      "  after the third object node (a repeated type counts), objects + structure: %d/%d = "
      "%.1f%%\n",
      node_right, node_total, pct(node_right, node_total));
  std::printf("  confusion after 3 types (truth -> leading, objects + structure):");
  for (const auto& [truth, row] : confusion) {
    for (const auto& [leading, count] : row) {
      if (leading != truth) std::printf(" %s->%s %d", truth.c_str(), leading.c_str(), count);
    }
  }
  std::printf("\n");
  std::printf(
      "  corridor visits with 3 object types: leading corridor after the third %d/%d = %.1f%% "
      "(objects only %d = %.1f%%); all places after 3 types: %d/%d = %.1f%% (objects only %d = "
      "%.1f%%)\n",
      cor3_right, cor3_total, pct(cor3_right, cor3_total), cor3_obj_right,
      pct(cor3_obj_right, cor3_total), cat_right + cor3_right, cat_total + cor3_total,
      pct(cat_right + cor3_right, cat_total + cor3_total), obj_right + cor3_obj_right,
      pct(obj_right + cor3_obj_right, cat_total + cor3_total));
  std::printf(
      "category at the end of the visit (rooms): selected in %d/%d = %.1f%%, right in %d = "
      "%.1f%% of the visits (objects only: right in %d = %.1f%%)\n",
      end_decided, end_total, pct(end_decided, end_total), end_right, pct(end_right, end_total),
      end_obj_right, pct(end_obj_right, end_total));
  std::printf(
      "corridor visits at their end: selected corridor %d/%d = %.1f%% (objects only %d = %.1f%%); "
      "leading corridor %d = %.1f%% (objects only %d = %.1f%%)\n",
      corridor_right, corridor_total, pct(corridor_right, corridor_total), corridor_obj_right,
      pct(corridor_obj_right, corridor_total), corridor_leading,
      pct(corridor_leading, corridor_total), corridor_obj_leading,
      pct(corridor_obj_leading, corridor_total));
  std::printf(
      "recognition of revisited rooms (2 objects moved): %d/%d = %.1f%% (goal >= 95%%; "
      "paper 0.60 belief), false matches %d over %d revisits and %d first visits\n",
      rec_right, rec_total, 100.0 * rec_right / std::max(1, rec_total), false_match, rec_total,
      novel_visits);
  std::printf(
      "place update (end of visit: classify, recognise, update or add): median %.1f us, "
      "max %.1f us over %zu visits (goal <= 1 ms)\n",
      Median(update_us),
      update_us.empty() ? 0.0 : *std::max_element(update_us.begin(), update_us.end()),
      update_us.size());
  std::printf("classification per object: %.0f ns\n", classify_ns[0]);
  std::printf(
      "doors: %d/%d found (%.1f%%, goal >= 95%%; paper 14/15), %d false doors over %d "
      "runs = %.2f per run (goal <= 1; paper 3), detection + tracking %.1f us (thread CPU) per "
      "scan "
      "over %ld scans (goal <= 50 us)\n",
      doors_found, doors_total, 100.0 * doors_found / std::max(1, doors_total), false_doors, n,
      static_cast<double>(false_doors) / n, door_us / std::max(1L, scans), scans);
}

#if SOMKB_FIGURES_HAVE_KB
double CpuMicros() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return t.tv_sec * 1e6 + t.tv_nsec * 1e-3;
}

// place_category/3 through the query path (KnowledgeBase::AskAll, what `somkb
// query` and the server's ask op run) on a KB holding one recorded floor.
void KbFigures(const cm::PlaceConcepts& concepts) {
  std::printf("\n== 2b. The map in the KB ==\n");
  if (!cm::RegisterCogmapExtension().ok()) return;
  auto kb = somkb::reason::KnowledgeBase::OpenMemory();
  if (!kb.ok()) {
    std::printf("KB: %s\n", kb.status().message().c_str());
    return;
  }
  const cm::OfficeFloor floor = cm::MakeOfficeFloor(1, 0);
  cm::SimOptions o;
  o.seed = 1;
  const cm::SimRun run = cm::SimulateRun(floor, o);
  cm::CogMapper mapper(cm::MapperOptions{}, &concepts);
  Drive(run, &mapper);
  const double t0 = CpuMicros();
  auto rec = cm::RecordCogMap(**kb, mapper, "floor1");
  const double record_us = CpuMicros() - t0;
  if (!rec.ok()) {
    std::printf("record: %s\n", rec.status().message().c_str());
    return;
  }
  std::vector<double> bound_us, all_us;
  size_t solutions = 0;
  for (int rep = 0; rep < 50; ++rep) {
    for (const cm::Place& p : mapper.places()) {
      const std::string goal = "place_category('" +
                               somkb::som::vocab::Knowrob("Place_P" + std::to_string(p.id)) +
                               "', C, B)";
      const double t = CpuMicros();
      auto sols = (*kb)->AskAll(goal);
      bound_us.push_back(CpuMicros() - t);
      if (sols.ok()) solutions += sols->size();
    }
    const double t = CpuMicros();
    auto sols = (*kb)->AskAll("place_category(P, C, B)");
    all_us.push_back(CpuMicros() - t);
  }
  std::printf(
      "recorded %d places, %d doors, %d objects, %d visits in %.0f us; "
      "place_category(+Place, C, B) (all its hypotheses): median %.1f us per query over %zu "
      "queries, %zu solutions (goal <= 100 us); place_category(P, C, B) over the %d places: "
      "median %.1f us (thread CPU)\n",
      rec->places, rec->doors, rec->objects, rec->visits, record_us, Median(bound_us),
      bound_us.size(), solutions, rec->places, Median(all_us));
}
#endif

void RealLogs() {
  std::printf("\n== 3. Doors in the shared CARMEN logs ==\n");
  const std::filesystem::path dir =
      std::filesystem::path(SOMKB_SHARED_DIR) / "data" / "laser_carmen";
  if (!std::filesystem::exists(dir)) {
    std::printf("skipped: %s is absent\n", dir.c_str());
    return;
  }
  for (const char* name :
       {"intel-corrected.log", "freiburg-101-corrected.log", "freiburg-079-corrected.log.gz",
        "aces-corrected.log", "csail-corrected.log"}) {
    somkb::Result<cm::CarmenLog> log = cm::ReadCarmenLog((dir / name).string());
    if (!log.ok()) {
      std::printf("%s: %s\n", name, log.status().message().c_str());
      continue;
    }
    cm::CogMapper mapper(cm::MapperOptions{}, nullptr);
    size_t candidates = 0;
    for (const cm::LaserScan& s : log->scans) {
      candidates += cm::DetectDoors(s, cm::DoorDetectorOptions{}).size();
      mapper.AddScan(s);
    }
    mapper.Finish();
    const std::vector<cm::DoorTrack> doors = mapper.tracker().Confirmed();
    // Kept as one: a door the log comes back to is the same hypothesis on its
    // later passes (passes > 1), not a second door beside the first.
    int revisited = 0, max_passes = 0, near_pairs = 0;
    for (size_t i = 0; i < doors.size(); ++i) {
      revisited += doors[i].passes > 1;
      max_passes = std::max(max_passes, doors[i].passes);
      for (size_t j = i + 1; j < doors.size(); ++j) {
        const Eigen::Vector2d di = (doors[i].b - doors[i].a).normalized();
        const Eigen::Vector2d dj = (doors[j].b - doors[j].a).normalized();
        near_pairs += (doors[i].Centre() - doors[j].Centre()).norm() < 1.0 &&
                      std::abs(di.dot(dj)) > std::cos(20 * 3.14159265358979 / 180);
      }
    }
    std::printf(
        "%-30s %5zu scans: %5zu door candidates, %3zu doors confirmed, %3d of them passed "
        "more than once and kept as one (up to %d passes), %d pairs of parallel doors within "
        "1 m (a door split in two would show here), %2zu crossed (place links), %2zu places, "
        "%.1f us (thread CPU) per scan\n",
        name, log->scans.size(), candidates, doors.size(), revisited, max_passes, near_pairs,
        mapper.doors().size(), mapper.places().size(),
        mapper.door_detection_us() / std::max<size_t>(1, log->scans.size()));
    if (g_verbose) {
      for (const cm::DoorTrack& d : doors) {
        std::printf("    door %d at (%.2f, %.2f) width %.2f m, %d sightings, %d passes\n", d.id,
                    d.Centre().x(), d.Centre().y(), d.width, d.hits, d.passes);
      }
    }
  }
  std::printf(
      "(the shared logs come without doors marked by hand: recall and false doors on them "
      "are not measured; --verbose lists each door for checking against the maps)\n");
}

}  // namespace

int main(int argc, char** argv) {
  int floors = 20;
  bool real = true;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--floors") && i + 1 < argc) {
      floors = std::atoi(argv[++i]);
    } else if (!std::strcmp(argv[i], "--no-real")) {
      real = false;
    } else if (!std::strcmp(argv[i], "--first-seed") && i + 1 < argc) {
      g_first_seed = static_cast<unsigned>(std::atoi(argv[++i]));
    } else if (!std::strcmp(argv[i], "--verbose")) {
      g_verbose = true;
    } else if (!std::strcmp(argv[i], "--uniform-prior")) {
      g_uniform_prior = true;
    } else if (!std::strcmp(argv[i], "--objects-only")) {
      g_objects_only = true;
    } else if (!std::strcmp(argv[i], "--structure-floors") && i + 1 < argc) {
      g_structure_floors = std::atoi(argv[++i]);
    } else if (!std::strcmp(argv[i], "--structure")) {
      g_structure = true;
    } else {
      std::fprintf(stderr,
                   "usage: cogmap_figures [--floors N] [--first-seed S] [--no-real] [--verbose] "
                   "[--uniform-prior] [--objects-only] [--structure] [--structure-floors N]\n");
      return 2;
    }
  }
  PaperExperiment();
  Floors(floors);
#if SOMKB_FIGURES_HAVE_KB
  KbFigures(TrainedConcepts());
#endif
  if (real) RealLogs();
  return 0;
}
