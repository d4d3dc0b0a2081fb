// SPDX-License-Identifier: BSD-3-Clause
//
// `somkb articulation TRAJECTORY.txt [--format json]`: the articulation model
// (rigid, prismatic or revolute) of a handle trajectory in TUM format.
#include <cstdio>
#include <memory>
#include <string>

#include "cli/commands.h"
#include "somkb/mapping/articulation.h"
#include "somkb/mapping/capture.h"
#include "somkb/mapping/episode_kb.h"
#include "somkb/reason/knowledge_base.h"

namespace somkb::cli {

void RegisterArticulationCommand(CLI::App& app, CliContext& ctx) {
  auto path = std::make_shared<std::string>();
  auto format = std::make_shared<std::string>("text");
  auto options = std::make_shared<mapping::ArticulationOptions>();
  CLI::App* cmd = app.add_subcommand("articulation",
                                     "Learn the joint (rigid, prismatic, revolute) of a handle "
                                     "trajectory (TUM: t tx ty tz qx qy qz qw)");
  cmd->add_option("TRAJECTORY", *path, "TUM trajectory file of the handle while opening")
      ->required();
  cmd->add_option("--format", *format, "text or json")
      ->check(CLI::IsMember({"text", "json"}))
      ->capture_default_str();
  cmd->add_option("--position-sigma", options->position_sigma_m,
                  "Tracker position noise per axis (metres)")
      ->capture_default_str();
  cmd->add_option("--orientation-sigma", options->orientation_sigma_rad,
                  "Tracker orientation noise (radians)")
      ->capture_default_str();
  cmd->callback([&ctx, path, format, options]() {
    ctx.run = [path, format, options]() -> int {
      Result<std::vector<mapping::StampedPose>> poses = mapping::ReadTumTrajectory(*path);
      if (!poses.ok()) return Fail(poses.status().message());
      Result<mapping::ArticulationModel> model =
          mapping::LearnArticulation(mapping::SamplesFromPoses(*poses), *options);
      if (!model.ok()) return Fail(*path + ": " + model.status().message());
      if (*format == "json")
        std::printf("%s\n", mapping::ArticulationModelJson(*model).c_str());
      else
        std::printf("%s", mapping::ArticulationModelText(*model).c_str());
      return 0;
    };
  });
}

namespace {

// One line per recorded episode, for people.
std::string EpisodeLine(const mapping::EpisodeOutcome& o) {
  if (!o.status.ok()) return o.dir + ": not recorded: " + o.status.message();
  std::string line = o.dir + ": " + mapping::JointModelTypeName(o.result->joint.type);
  if (o.record) {
    line += " " + mapping::EpisodeRecordVerb(*o.record) + " " + o.record->part_iri;
    if (!o.record->joint_iri.empty()) line += ", joint " + o.record->joint_iri;
    line += ", trajectory " + o.record->trajectory_iri;
  }
  return line;
}

std::string FirstMapIri(const reason::KnowledgeBase& kb) {
  reason::AskOptions one;
  one.limit = 1;
  auto maps = kb.AskAll("rdfs_individual_of(M, knowrob:'SemanticEnvironmentMap')", one);
  if (!maps.ok() || maps->empty() || maps->front().bindings.empty()) return {};
  return maps->front().bindings[0].value.text;
}

}  // namespace

void RegisterObserveOpeningCommand(CLI::App& app, CliContext& ctx) {
  auto dir = std::make_shared<std::string>();
  CLI::App* cmd = app.add_subcommand(
      "observe-opening",
      "Add one opening episode (a capture's interactions/NAME folder) to the map in --kb: "
      "the part, its cupboard, the learnt joint and the opening trajectory");
  cmd->add_option("EPISODE_DIR", *dir, "Episode folder (rgb/, depth/, handle_trajectory.txt, ...)")
      ->required();
  cmd->callback([&ctx, dir]() {
    ctx.run = [&ctx, dir]() -> int {
      if (ctx.kb_path.empty())
        return Fail("observe-opening: give the map's KB with --kb FILE.db (before the command)");
      auto kb = reason::KnowledgeBase::Open(ctx.kb_path);
      if (!kb.ok()) return Fail(ctx.kb_path + ": " + kb.status().message());
      auto r = mapping::ProcessEpisode(*dir);
      if (!r.ok()) return Fail(*dir + ": " + r.status().message());
      mapping::EpisodeRecordOptions options;
      options.map_iri = FirstMapIri(**kb);
      mapping::EpisodeOutcome o;
      o.dir = *dir;
      o.result = *r;
      auto rec = mapping::RecordEpisode(**kb, *r, options);
      if (!rec.ok())
        return Fail(*dir + ": recording in " + ctx.kb_path + ": " + rec.status().message());
      o.record = *rec;
      if (!ctx.quiet) std::printf("%s\n", EpisodeLine(o).c_str());
      return 0;
    };
  });
}

}  // namespace somkb::cli
