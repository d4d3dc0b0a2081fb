// SPDX-License-Identifier: BSD-3-Clause
//
// PCD reading through PCL's PCDReader (ascii, binary, binary_compressed).
// Fields are read from the raw blob so that both `rgb` (packed float) and
// `rgba` (uint32) work and nothing depends on PCL's field-name matching.
#include <pcl/PCLPointCloud2.h>
#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>

#include <cstring>
#include <filesystem>
#include <limits>

#include "somkb/mapping/capture.h"

namespace somkb::mapping {

Result<View> LoadPcdView(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    return NotFoundError(path + ": PCD file missing; restore it or pass --skip-bad");
  }
  // PCL prints its own diagnostics; ours name the file, so keep PCL quiet.
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
  pcl::PCLPointCloud2 blob;
  Eigen::Vector4f origin;
  Eigen::Quaternionf orientation;
  int version = 0;
  pcl::PCDReader reader;
  int rc = -1;
  try {
    rc = reader.read(path, blob, origin, orientation, version, 0);
  } catch (const std::exception& e) {
    return CorruptionError(path + ": unreadable PCD (" + e.what() +
                           "); re-export it or pass --skip-bad");
  }
  if (rc < 0) {
    return CorruptionError(path +
                           ": unreadable PCD (bad header, or fewer points than its header "
                           "declares: truncated?); re-export it or pass --skip-bad");
  }
  const std::size_t n = static_cast<std::size_t>(blob.width) * blob.height;
  if (blob.data.size() < n * blob.point_step) {
    return CorruptionError(
        path + ": holds " +
        std::to_string(blob.data.size() / std::max<std::uint32_t>(1, blob.point_step)) +
        " points but its header declares " + std::to_string(n) +
        "; re-export it or pass --skip-bad");
  }
  int ox = -1, oy = -1, oz = -1, oc = -1;
  for (const auto& f : blob.fields) {
    const bool f32 = f.datatype == pcl::PCLPointField::FLOAT32;
    if (f.name == "x" && f32) ox = static_cast<int>(f.offset);
    if (f.name == "y" && f32) oy = static_cast<int>(f.offset);
    if (f.name == "z" && f32) oz = static_cast<int>(f.offset);
    if ((f.name == "rgb" || f.name == "rgba") && f.count == 1 &&
        (f.datatype == pcl::PCLPointField::FLOAT32 || f.datatype == pcl::PCLPointField::UINT32)) {
      oc = static_cast<int>(f.offset);
    }
  }
  if (ox < 0 || oy < 0 || oz < 0) {
    return CorruptionError(path + ": needs float fields x, y and z; this PCD has none usable");
  }
  View v;
  v.info.depth_path = path;
  if (blob.height > 1) {
    v.width = static_cast<int>(blob.width);
    v.height = static_cast<int>(blob.height);
  }
  v.points.resize(n);
  if (oc >= 0) v.colors.resize(n);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t* p = blob.data.data() + i * blob.point_step;
    float x, y, z;
    std::memcpy(&x, p + ox, 4);
    std::memcpy(&y, p + oy, 4);
    std::memcpy(&z, p + oz, 4);
    if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) x = y = z = nan;
    v.points[i] = Eigen::Vector3f(x, y, z);
    if (oc >= 0) {
      std::uint32_t rgba;
      std::memcpy(&rgba, p + oc, 4);
      v.colors[i] = {static_cast<std::uint8_t>((rgba >> 16) & 0xff),
                     static_cast<std::uint8_t>((rgba >> 8) & 0xff),
                     static_cast<std::uint8_t>(rgba & 0xff)};
    }
  }
  // An organised coloured cloud is an RGB-D frame: its grey image gives the
  // views features (wide baselines, appearance loops) as PNG frames do.
  if (oc >= 0 && v.organised()) {
    v.gray.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const auto& c = v.colors[i];
      v.gray[i] = static_cast<std::uint8_t>((299 * c[0] + 587 * c[1] + 114 * c[2] + 500) / 1000);
    }
  }
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = orientation.normalized().toRotationMatrix().cast<double>();
  pose.translation() = origin.head<3>().cast<double>();
  v.info.pose_guess = pose;
  return v;
}

}  // namespace somkb::mapping
