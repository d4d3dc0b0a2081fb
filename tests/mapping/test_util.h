// SPDX-License-Identifier: BSD-3-Clause
//
// Helpers shared by the mapping tests.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "somkb/mapping/capture.h"
#include "somkb/mapping/interpret.h"
#include "somkb/sim/simulator.h"

namespace somkb::mapping::test_support {

// A fresh temporary folder, unique per test name and process, removed at the end.
class TempDir {
 public:
  explicit TempDir(const std::string& name)
      : path_(std::filesystem::temp_directory_path() /
              ("somkb_mapping_" + name + "_" + std::to_string(::getpid()))) {
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

// A small, fast capture: a 3-cabinet kitchen rendered at `width` pixels wide
// (Kinect intrinsics scaled), `frames` frames, `interactions` opening episodes.
inline sim::SimulatorOptions SmallSimOptions(
    const std::filesystem::path& out, int width, int frames, uint64_t seed, int interactions) {
  sim::SimulatorOptions o;
  o.out = out.string();
  o.frames = frames;
  o.kitchen.seed = seed;
  o.kitchen.cabinets = 3;
  o.intrinsics.width = width;
  o.intrinsics.height = width * 3 / 4;
  o.intrinsics.fx = o.intrinsics.fy = 525.0 * width / 640.0;
  o.intrinsics.cx = (width - 1) / 2.0;
  o.intrinsics.cy = (o.intrinsics.height - 1) / 2.0;
  o.interactions = interactions;
  return o;
}

// ../shared/data (real Kinect frames, TUM sequences) seen from the working
// folder or any folder above it; empty when absent (the caller skips).
inline std::filesystem::path SharedData() {
  namespace fs = std::filesystem;
  for (fs::path p = fs::current_path(); p.has_parent_path() && p != p.root_path();
       p = p.parent_path()) {
    if (fs::exists(p / "shared" / "data")) return p / "shared" / "data";
    if (fs::exists(p / ".." / "shared" / "data")) return p / ".." / "shared" / "data";
  }
  return {};
}

// The true camera pose of every frame, or nullopt when a frame has none.
inline std::optional<std::vector<Eigen::Isometry3d>> TruePoses(const Capture& capture) {
  std::vector<Eigen::Isometry3d> poses;
  for (const auto& f : capture.frames()) {
    if (!f.truth) return std::nullopt;
    poses.push_back(*f.truth);
  }
  return poses;
}

// Simulates the capture of `options` and opens it.
inline Result<Capture> SimulateAndOpen(const sim::SimulatorOptions& options) {
  auto made = sim::SimulateCapture(options);
  if (!made.ok()) return made.status();
  return Capture::Open(options.out);
}

// Simulates the capture of `options` and interprets it at the true poses.
inline Result<SemanticMap> SimulateAndInterpret(const sim::SimulatorOptions& options) {
  auto capture = SimulateAndOpen(options);
  if (!capture.ok()) return capture.status();
  const auto poses = TruePoses(*capture);
  if (!poses) return InvalidArgumentError(options.out + ": a simulated frame has no true pose");
  return InterpretCapture(*capture, *poses);
}

// One real organised frame (a PCD) interpreted alone, the camera's -y up.
inline Result<SemanticMap> InterpretPcdFrame(const std::filesystem::path& pcd) {
  auto view = LoadPcdView(pcd.string());
  if (!view.ok()) return view.status();
  std::vector<PosedView> views(1);
  views[0].view = std::move(*view);
  return Interpret(views, Eigen::Vector3d(0, -1, 0));
}

}  // namespace somkb::mapping::test_support
