// SPDX-License-Identifier: BSD-3-Clause
//
// `somkb simulate`: writes a generated kitchen capture with ground truth
// (TUM RGB-D layout, see include/somkb/sim/simulator.h).
#include <chrono>
#include <cstdio>
#include <memory>
#include <string>

#include "cli/commands.h"
#include "somkb/sim/simulator.h"

namespace somkb::cli {

void RegisterSimulateCommand(CLI::App& app, CliContext& ctx) {
  auto options = std::make_shared<sim::SimulatorOptions>();
  auto path = std::make_shared<std::string>("sweep");
  auto no_noise = std::make_shared<bool>(false);
  CLI::App* cmd = app.add_subcommand(
      "simulate",
      "Render a generated kitchen as a Kinect RGB-D capture (TUM layout) with ground truth");
  auto& o = *options;
  cmd->add_option("--out", o.out,
                  "Capture folder to write (created; must be empty unless --overwrite)")
      ->required();
  cmd->add_option("--seed", o.kitchen.seed,
                  "Kitchen and noise seed; the same seed gives identical bytes")
      ->capture_default_str();
  cmd->add_option("--frames", o.frames, "Views in the main sequence")->capture_default_str();
  cmd->add_option("--path", *path,
                  "Camera path: sweep (PR2 head pan/tilt from a few base poses) or handheld")
      ->capture_default_str();
  cmd->add_option("--cabinets", o.kitchen.cabinets,
                  "Base cabinet units (cupboards and drawer stacks)")
      ->capture_default_str();
  cmd->add_option("--wall-cabinets", o.kitchen.wall_cabinets,
                  "Wall cupboards (-1: one per base unit)")
      ->capture_default_str();
  cmd->add_option("--items", o.kitchen.items, "Cups, plates and bottles (-1: a few per surface)")
      ->capture_default_str();
  cmd->add_option("--room-width", o.kitchen.room_width, "Room width in metres (0: fit the run)")
      ->capture_default_str();
  cmd->add_option("--room-depth", o.kitchen.room_depth, "Room depth in metres")
      ->capture_default_str();
  cmd->add_option("--room-height", o.kitchen.room_height, "Room height in metres")
      ->capture_default_str();
  cmd->add_option("--width", o.intrinsics.width, "Image width in pixels")->capture_default_str();
  cmd->add_option("--height", o.intrinsics.height, "Image height in pixels")->capture_default_str();
  cmd->add_option("--fx", o.intrinsics.fx, "Focal length x (pixels)")->capture_default_str();
  cmd->add_option("--fy", o.intrinsics.fy, "Focal length y (pixels)")->capture_default_str();
  cmd->add_option("--cx", o.intrinsics.cx, "Principal point x")->capture_default_str();
  cmd->add_option("--cy", o.intrinsics.cy, "Principal point y")->capture_default_str();
  cmd->add_option("--max-range", o.noise.max_range, "No depth beyond this (metres)")
      ->capture_default_str();
  cmd->add_option("--sigma-z", o.noise.sigma_z_coefficient, "Depth noise sigma_z / z^2 (1/m)")
      ->capture_default_str();
  cmd->add_flag("--no-noise", *no_noise,
                "Exact depth and colour (no noise, no edge or grazing dropout)");
  cmd->add_option("--odom-drift", o.odom_drift, "Odometry drift over the run (metres)")
      ->capture_default_str();
  cmd->add_option("--odom-drift-deg", o.odom_drift_deg, "Odometry yaw drift over the run (degrees)")
      ->capture_default_str();
  cmd->add_option("--odom-noise", o.odom_noise, "Odometry random walk per frame (metres)")
      ->capture_default_str();
  cmd->add_option("--odom-noise-deg", o.odom_noise_deg, "Odometry random walk per frame (degrees)")
      ->capture_default_str();
  cmd->add_option("--interactions", o.interactions, "Opening episodes to write under interactions/")
      ->capture_default_str();
  cmd->add_option("--trajectory-noise", o.trajectory_noise,
                  "Noise of the recorded handle trajectories (metres)")
      ->capture_default_str();
  cmd->add_option("--threads", o.threads, "Render threads")->capture_default_str();
  cmd->add_option("--png-compression", o.png_compression, "PNG zlib level 0..9")
      ->capture_default_str();
  cmd->add_flag("--overwrite", o.overwrite, "Replace the capture already in --out");

  cmd->callback([&ctx, options, path, no_noise]() {
    ctx.run = [&ctx, options, path, no_noise]() {
      sim::SimulatorOptions opts = *options;
      if (*path == "sweep") {
        opts.path = sim::CameraPathKind::kSweep;
      } else if (*path == "handheld") {
        opts.path = sim::CameraPathKind::kHandheld;
      } else {
        return Fail("--path " + *path + " is not a camera path; use sweep or handheld");
      }
      if (*no_noise) {
        opts.noise.enabled = false;
        opts.odom_noise = 0;
        opts.odom_noise_deg = 0;
      }
      const auto start = std::chrono::steady_clock::now();
      Result<sim::CaptureSummary> result = sim::SimulateCapture(opts);
      if (!result.ok()) return Fail(result.status().ToString());
      const double wall =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      if (!ctx.quiet) {
        const sim::CaptureSummary& s = *result;
        std::printf(
            "simulate: wrote %d frames (%s path, seed %llu) and %d opening episodes to %s\n",
            s.frames, path->c_str(), static_cast<unsigned long long>(opts.kitchen.seed),
            s.interactions, opts.out.c_str());
        std::printf(
            "simulate: %.1f MB, %.0f kB per frame (rgb+depth PNG); render %.2f s (%.0f ms/frame, "
            "%.2f Mrays/s), "
            "encode+write %.2f s, total %.2f s\n",
            s.bytes / 1e6, s.frames ? s.frame_bytes / 1e3 / s.frames : 0.0, s.render_seconds,
            s.frames ? 1e3 * s.render_seconds / s.frames : 0.0,
            s.render_seconds > 0 ? s.rays / 1e6 / (s.render_seconds + 1e-12) : 0.0, s.write_seconds,
            wall);
        for (const std::string& id : s.interaction_ids)
          std::printf("simulate: episode interactions/%s/\n", id.c_str());
      }
      return 0;
    };
  });
}

}  // namespace somkb::cli
