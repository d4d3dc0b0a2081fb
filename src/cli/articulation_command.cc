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

}  // namespace somkb::cli
