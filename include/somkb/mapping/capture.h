// SPDX-License-Identifier: BSD-3-Clause
//
// Capture readers: a folder of RGB-D views as TUM publishes them, as the
// somkb simulator writes them (TUM layout plus odometry.txt and camera.json),
// or a folder of PCD files. Opening a capture reads only the frame lists;
// views are loaded one at a time (streamed) with Capture::LoadView.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "somkb/base/result.h"
#include "somkb/base/status.h"
#include "somkb/mapping/camera.h"

namespace somkb::mapping {

// TUM's published calibrations, used when a TUM folder has no camera file.
enum class TumCamera { kFreiburg1, kFreiburg2, kFreiburg3, kRosDefault };

// Intrinsics of the named TUM camera (fr1/fr2/fr3 from TUM's file_formats page).
CameraIntrinsics TumDefaultIntrinsics(TumCamera camera);

// Parses "fr1", "freiburg2", "ros" ... (for command-line flags).
Result<TumCamera> ParseTumCamera(const std::string& name);

// What kind of folder a capture is.
enum class CaptureKind { kTum, kSimulator, kPcdFolder };

// Human-readable name of a capture kind ("tum", "simulator", "pcd").
const char* CaptureKindName(CaptureKind kind);

// Options of Capture::Open.
struct CaptureOptions {
  TumCamera tum_camera = TumCamera::kFreiburg1;  // when no camera.json/yaml
  double max_association_dt = 0.02;              // s, rgb <-> depth (TUM's 20 ms)
  int max_frames = 0;                            // 0 = all; else the first N
  int frame_stride = 1;                          // take every k-th frame
};

// One frame as listed by the capture, before its files are read.
struct FrameInfo {
  double timestamp = 0.0;                       // s; the rgb frame's time (PCD: file time or index)
  std::string rgb_path;                         // absolute; empty for PCD folders
  std::string depth_path;                       // absolute depth PNG, or the PCD file
  std::optional<Eigen::Isometry3d> pose_guess;  // camera-to-world (odometry, VIEWPOINT)
  std::optional<Eigen::Isometry3d> truth;       // camera-to-world ground truth
};

// A loaded view: points in the camera optical frame (x right, y down, z
// forward, metres). Organised when width*height == points.size(); invalid
// points are NaN there.
struct View {
  FrameInfo info;
  int width = 0;
  int height = 0;
  std::vector<Eigen::Vector3f> points;
  std::vector<std::array<std::uint8_t, 3>> colors;  // RGB; empty when none
  std::vector<std::uint8_t> gray;                   // width*height for RGB-D frames; else empty
  bool organised() const {
    return width > 0 && height > 0 &&
           points.size() == static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  }
};

// A capture folder with its frame list; views are read on demand.
class Capture {
 public:
  // Detects the folder kind and reads its lists (rgb.txt, depth.txt,
  // groundtruth.txt, odometry.txt, camera file, or the *.pcd names). Errors
  // name the file and line at fault.
  static Result<Capture> Open(const std::string& dir, const CaptureOptions& options = {});

  CaptureKind kind() const { return kind_; }
  const std::string& dir() const { return dir_; }
  const CameraIntrinsics& intrinsics() const { return intrinsics_; }
  // Raw depth-image units per metre (TUM and the simulator: 5000).
  double depth_scale() const { return depth_scale_; }
  // Where the intrinsics came from ("camera.json", "tum fr1 default"...).
  const std::string& intrinsics_source() const { return intrinsics_source_; }
  const std::vector<FrameInfo>& frames() const { return frames_; }
  std::size_t size() const { return frames_.size(); }
  bool has_truth() const;
  bool has_pose_guess() const;

  // Reads frame i's files into a view; a missing, truncated or corrupt file
  // gives an error that names it.
  Result<View> LoadView(std::size_t i) const;

 private:
  CaptureKind kind_ = CaptureKind::kTum;
  std::string dir_;
  CameraIntrinsics intrinsics_;
  double depth_scale_ = 5000.0;
  std::string intrinsics_source_;
  std::vector<FrameInfo> frames_;
};

// Reads an RGB-D frame: 16-bit depth PNG (+ optional 8-bit colour PNG) back
// projected with the intrinsics. Exposed for tools and tests.
Result<View> LoadRgbdFrame(const FrameInfo& info,
                           const CameraIntrinsics& intrinsics,
                           double depth_scale = 5000.0);

// Reads one PCD file (ascii, binary or binary_compressed; x y z with optional
// rgb/rgba); VIEWPOINT becomes info.pose_guess.
Result<View> LoadPcdView(const std::string& path);

// One timed pose in TUM's trajectory format ("t tx ty tz qx qy qz qw").
struct StampedPose {
  double timestamp = 0.0;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
};

// Reads a TUM trajectory file (groundtruth.txt, odometry.txt); '#' lines skipped.
Result<std::vector<StampedPose>> ReadTumTrajectory(const std::string& path);

// Writes a TUM trajectory file, 6 decimals for time, 6 for poses.
Status WriteTumTrajectory(const std::string& path, const std::vector<StampedPose>& poses);

// The pose at time t, interpolated (slerp) between the two nearest entries of a
// time-sorted trajectory; nullopt when t is more than max_gap from both.
std::optional<Eigen::Isometry3d> InterpolatePose(const std::vector<StampedPose>& trajectory,
                                                 double t,
                                                 double max_gap);

}  // namespace somkb::mapping
