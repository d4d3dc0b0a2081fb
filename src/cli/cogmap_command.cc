// SPDX-License-Identifier: BSD-3-Clause
//
// `somkb cogmap simulate` and `somkb cogmap run`: the object-based cognitive
// map of places (include/somkb/cogmap/).
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>

#include "cli/commands.h"
#include "somkb/cogmap/carmen_log.h"
#include "somkb/cogmap/cogmap_kb.h"
#include "somkb/cogmap/concept_learning.h"
#include "somkb/cogmap/map_image.h"
#include "somkb/cogmap/mapper.h"
#include "somkb/cogmap/office_sim.h"

namespace somkb::cli {
namespace {

using nlohmann::json;

std::string PlaceName(int id) { return id < 0 ? "" : "P" + std::to_string(id); }

json MapJson(const cogmap::CogMapper& m) {
  json places = json::array();
  for (const cogmap::Place& p : m.places()) {
    json objects = json::array();
    for (const cogmap::ObjectNode& o : p.objects) {
      objects.push_back({{"id", o.id},
                         {"type", o.type},
                         {"position", {o.position.x(), o.position.y(), o.position.z()}},
                         {"sigma",
                          {std::sqrt(o.covariance(0, 0)), std::sqrt(o.covariance(1, 1)),
                           std::sqrt(o.covariance(2, 2))}},
                         {"existence", o.existence}});
    }
    json doors = json::array();
    for (int d : p.doors) doors.push_back("D" + std::to_string(d));
    const Eigen::Vector2d c = m.PlaceCentre(p.id);
    places.push_back({{"id", PlaceName(p.id)},
                      {"category", p.category},
                      {"belief", p.category_belief},
                      {"visits", p.visits},
                      {"reference", {p.reference.x, p.reference.y, p.reference.theta}},
                      {"centre", {c.x(), c.y()}},
                      {"doors", doors},
                      {"relations", p.relations.size()},
                      {"objects", objects}});
  }
  json doors = json::array();
  for (const cogmap::Door& d : m.doors()) {
    json between = json::array();
    for (int s = 0; s < 2; ++s) {
      between.push_back(d.places[s] < 0 ? json(nullptr) : json(PlaceName(d.places[s])));
    }
    doors.push_back({{"id", "D" + std::to_string(d.id)},
                     {"between", between},
                     {"position", {d.Centre().x(), d.Centre().y()}},
                     {"width", d.width},
                     {"ends", {{d.a.x(), d.a.y()}, {d.b.x(), d.b.y()}}}});
  }
  json visits = json::array();
  for (const cogmap::VisitRecord& v : m.visits()) {
    json cls = json::array();
    for (const cogmap::VisitRecord::Step& c : v.classification) {
      cls.push_back({{"object", c.type},
                     {"leading", c.leading},
                     {"belief", c.belief},
                     {"decided", c.decided}});
    }
    json rec = nullptr;
    if (v.recognition.best.place >= 0) {
      rec = {{"place", PlaceName(v.recognition.best.place)},
             {"matches", v.recognition.best.matches},
             {"score", v.recognition.best.score},
             {"recognised", v.recognition.recognised}};
    }
    visits.push_back({{"place", PlaceName(v.place)},
                      {"t", {v.t_begin, v.t_end}},
                      {"door", v.door < 0 ? json(nullptr) : json("D" + std::to_string(v.door + 1))},
                      {"outcome", v.outcome},
                      {"category", v.category},
                      {"objects", v.objects},
                      {"classification", cls},
                      {"recognition", rec}});
  }
  int hypotheses = 0;
  for (const cogmap::DoorTrack& t : m.tracker().tracks()) hypotheses += t.confirmed ? 1 : 0;
  return {{"scans", m.scans()},
          {"confirmed_door_hypotheses", hypotheses},
          {"places", places},
          {"doors", doors},
          {"visits", visits}};
}

int RunCommand(const CliContext& ctx,
               const std::string& log_path,
               const std::string& objects_path,
               const std::string& concepts_path,
               std::string png_path,
               const std::string& json_path) {
  // Open the KB first: a bad --kb fails before minutes of mapping.
  std::unique_ptr<reason::KnowledgeBase> kb;
  if (!ctx.kb_path.empty()) {
    auto opened = reason::KnowledgeBase::Open(ctx.kb_path);
    if (!opened.ok()) return Fail(ctx.kb_path + ": " + opened.status().message());
    kb = std::move(*opened);
  }
  Result<cogmap::CarmenLog> log = cogmap::ReadCarmenLog(log_path);
  if (!log.ok()) return Fail(log.status().message());
  cogmap::MapperOptions options;
  std::vector<cogmap::ObjectDetection> detections;
  if (!objects_path.empty()) {
    Result<std::vector<cogmap::ObjectDetection>> d =
        cogmap::ReadDetections(objects_path, &options.mount);
    if (!d.ok()) return Fail(d.status().message());
    detections = std::move(*d);
    std::stable_sort(detections.begin(), detections.end(),
                     [](const auto& a, const auto& b) { return a.timestamp < b.timestamp; });
  }
  std::optional<cogmap::PlaceConcepts> concepts;
  if (!concepts_path.empty()) {
    std::ifstream in(concepts_path);
    if (!in) return Fail(concepts_path + ": cannot open the concepts file; check the path");
    std::stringstream text;
    text << in.rdbuf();
    Result<cogmap::PlaceConcepts> c = cogmap::PlaceConcepts::Parse(text.str(), concepts_path);
    if (!c.ok()) return Fail(c.status().message());
    concepts = std::move(*c);
  }
  cogmap::CogMapper mapper(options, concepts ? &*concepts : nullptr);
  size_t k = 0;
  const size_t n = log->scans.size();
  for (size_t i = 0; i < n; ++i) {
    mapper.AddScan(log->scans[i]);
    while (k < detections.size() && detections[k].timestamp <= log->scans[i].timestamp + 1e-9) {
      mapper.AddDetection(detections[k++]);
    }
    if (!ctx.quiet && ((i + 1) % 500 == 0 || i + 1 == n)) {
      std::fprintf(stderr, "cogmap: %zu/%zu scans, %zu doors, %zu places\n", i + 1, n,
                   mapper.doors().size(), mapper.places().size());
    }
  }
  mapper.Finish();
  const json out = MapJson(mapper);
  if (json_path.empty()) {
    std::cout << out.dump(2) << '\n';
  } else {
    std::ofstream f(json_path);
    f << out.dump(2) << '\n';
    if (!f) return Fail(json_path + ": cannot write the JSON; check the folder exists");
  }
  if (png_path.empty()) {
    std::string stem = std::filesystem::path(log_path).filename().string();
    for (const char* ext : {".gz", ".log", ".carmen"}) {
      if (stem.ends_with(ext)) stem.resize(stem.size() - std::string(ext).size());
    }
    png_path = stem + ".places.png";
  }
  const cogmap::OccupancyGrid grid = cogmap::OccupancyGrid::FromScans(log->scans);
  const Status s = cogmap::WritePng(png_path, cogmap::RenderPlaceGraph(grid, mapper), grid.width(),
                                    grid.height());
  if (!s.ok()) return Fail(s.message());
  if (kb) {
    Result<cogmap::CogMapRecord> rec =
        cogmap::RecordCogMap(*kb, mapper, std::filesystem::path(log_path).filename().string());
    if (!rec.ok()) {
      return Fail(log_path + ": recording the place map in " + ctx.kb_path + ": " +
                  rec.status().message());
    }
    if (!ctx.quiet) {
      std::fprintf(stderr,
                   "cogmap: recorded %s in %s: %d places, %d doors, %d objects, %d visits "
                   "(ask place_category/3, doors_between/3, objects_in_place/2, place_of/2, "
                   "recognised_place/3)\n",
                   rec->map.c_str(), ctx.kb_path.c_str(), rec->places, rec->doors, rec->objects,
                   rec->visits);
      std::fprintf(stderr, "cogmap: %d object relations%s%s%s%s\n", rec->relations,
                   rec->kitchen_map.empty() ? "" : "; the SOM+ map ", rec->kitchen_map.c_str(),
                   rec->kitchen_map.empty() ? "" : " joined to the floor as kitchen place ",
                   rec->kitchen_place.c_str());
    }
  }
  if (!ctx.quiet) {
    std::fprintf(stderr, "cogmap: %zu places, %zu doors; picture in %s (%dx%d, %.3f m/pixel)\n",
                 mapper.places().size(), mapper.doors().size(), png_path.c_str(), grid.width(),
                 grid.height(), grid.resolution());
  }
  return 0;
}

}  // namespace

void RegisterCogmapCommands(CLI::App& app, CliContext& ctx) {
  CLI::App* cmd = app.add_subcommand(
      "cogmap", "The object-based cognitive map of places: doors, places, objects (issue 19)");
  cmd->require_subcommand(1);

  struct SimArgs {
    cogmap::SimOptions options;
    std::string out;
    bool single_pass = false;
    int training_floors = 10;
    int structure_floors = 4;
  };
  auto sim = std::make_shared<SimArgs>();
  CLI::App* s = cmd->add_subcommand(
      "simulate",
      "Simulate an office floor: DIR/log.carmen (FLASER), detections.txt, truth.json, "
      "concepts.txt");
  s->add_option("--seed", sim->options.seed, "Floor and noise seed")->capture_default_str();
  s->add_option("--out", sim->out, "Output folder (created)")->required();
  s->add_option("--rooms", sim->options.rooms, "Rooms (0: 5 to 8 by the seed)")
      ->capture_default_str();
  s->add_option("--novel-rooms", sim->options.novel_rooms, "Rooms first visited on the second pass")
      ->capture_default_str();
  s->add_option("--moved", sim->options.moved_per_room,
                "Movable objects moved per room before the second pass")
      ->capture_default_str();
  s->add_flag("--single-pass", sim->single_pass, "No second pass");
  s->add_option("--training-floors", sim->training_floors,
                "Labelled floors (other seeds) the concepts.txt object statistics come from")
      ->capture_default_str();
  s->add_option("--structure-floors", sim->structure_floors,
                "Of those, the floors mapped (simulated runs) for the laser-structure statistics")
      ->capture_default_str();
  s->callback([&ctx, sim]() {
    ctx.run = [&ctx, sim]() {
      cogmap::SimOptions o = sim->options;
      o.second_pass = !sim->single_pass;
      const cogmap::OfficeFloor floor = cogmap::MakeOfficeFloor(o.seed, o.rooms);
      const cogmap::SimRun run = cogmap::SimulateRun(floor, o);
      // Training floors use seeds far from any test seed.
      const cogmap::PlaceConcepts concepts =
          cogmap::LearnConceptsWhileMapping(1000000u + o.seed * 100u, sim->training_floors,
                                            std::min(sim->structure_floors, sim->training_floors));
      const Status st = cogmap::WriteRun(run, concepts, sim->out);
      if (!st.ok()) return Fail(st.message());
      if (!ctx.quiet) {
        std::fprintf(stderr,
                     "cogmap simulate: %zu places, %zu doors, %zu objects, %zu scans, %zu "
                     "detections in %s\n",
                     floor.places.size(), floor.doors.size(), floor.objects.size(),
                     run.scans.size(), run.detections.size(), sim->out.c_str());
      }
      return 0;
    };
  });

  struct RunArgs {
    std::string log, objects, concepts, png, json;
  };
  auto args = std::make_shared<RunArgs>();
  CLI::App* r = cmd->add_subcommand(
      "run",
      "Build the place map from a CARMEN log (and object detections); JSON, a PNG, and with "
      "--kb the map recorded in the knowledge base");
  r->add_option("LOG", args->log, "CARMEN log (.log, .carmen or .gz)")->required();
  r->add_option("--objects", args->objects, "Object detections (see `cogmap simulate`)");
  r->add_option("--concepts", args->concepts,
                "Place concepts for classification (concepts.txt of `cogmap simulate`)");
  r->add_option("--png", args->png, "Picture of the place graph (default LOGNAME.places.png)");
  r->add_option("--json", args->json, "Write the place graph here instead of stdout");
  r->callback([&ctx, args]() {
    ctx.run = [&ctx, args]() {
      return RunCommand(ctx, args->log, args->objects, args->concepts, args->png, args->json);
    };
  });
}

}  // namespace somkb::cli
