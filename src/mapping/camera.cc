// SPDX-License-Identifier: BSD-3-Clause
#include "somkb/mapping/camera.h"

#include <cmath>
#include <string>

namespace somkb::mapping {

Status CameraIntrinsics::Validate() const {
  if (width < 8 || height < 8 || width > 8192 || height > 8192) {
    return InvalidArgumentError("image size " + std::to_string(width) + "x" +
                                std::to_string(height) +
                                " is out of range; pass --width/--height between 8 and 8192");
  }
  if (!(fx > 0) || !(fy > 0) || !std::isfinite(fx) || !std::isfinite(fy)) {
    return InvalidArgumentError(
        "focal lengths fx/fy must be positive; pass --fx/--fy > 0 (Kinect: 525)");
  }
  if (!std::isfinite(cx) || !std::isfinite(cy)) {
    return InvalidArgumentError("principal point cx/cy must be finite (Kinect: 319.5, 239.5)");
  }
  return Status::Ok();
}

}  // namespace somkb::mapping
