// SPDX-License-Identifier: BSD-3-Clause
//
// The pipeline's one camera model: pinhole intrinsics with depth registered to
// colour. Capture readers fill it, the pipeline projects with it, and the
// simulator (module sim) renders with it.
#pragma once

#include "somkb/base/status.h"

namespace somkb::mapping {

// Pinhole intrinsics; the defaults are the Kinect's (TUM RGB-D defaults).
struct CameraIntrinsics {
  int width = 640;
  int height = 480;
  double fx = 525.0;
  double fy = 525.0;
  double cx = 319.5;
  double cy = 239.5;
  // Ok, or which field is out of range and what a valid value is.
  Status Validate() const;
};

}  // namespace somkb::mapping
