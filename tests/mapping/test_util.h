// SPDX-License-Identifier: BSD-3-Clause
//
// Helpers shared by the mapping tests.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <string>
#include <system_error>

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

}  // namespace somkb::mapping::test_support
