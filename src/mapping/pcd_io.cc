// SPDX-License-Identifier: BSD-3-Clause
//
// PCD reading through PCL's PCDReader (ascii, binary, binary_compressed).
// Fields are read from the raw blob so that both `rgb` (packed float) and
// `rgba` (uint32) work and nothing depends on PCL's field-name matching.
#include <pcl/PCLPointCloud2.h>
#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "somkb/mapping/capture.h"

namespace somkb::mapping {
namespace {

// Checks a PCD header before PCL reads the file: PCL 1.13's reader
// dereferences null or allocates without bound on headers it cannot make
// sense of (no FIELDS line, an empty file, a size declared far past the
// data; found by tests/fuzz/pcd_fuzz.cc). The error names the file and line.
Status CheckPcdHeader(const std::string& path) {
  auto bad = [&](int line, const std::string& what) {
    return CorruptionError(path + (line > 0 ? ":" + std::to_string(line) : std::string()) + ": " +
                           what + "; re-export the cloud or pass --skip-bad");
  };
  std::error_code ec;
  const std::uintmax_t file_size = std::filesystem::file_size(path, ec);
  if (ec) return NotFoundError(path + ": cannot read its size (" + ec.message() + ")");
  if (file_size == 0) return bad(0, "empty file, not a PCD");
  std::ifstream in(path, std::ios::binary);
  if (!in) return NotFoundError(path + ": cannot open");
  size_t fields = 0, values = 0, point_bytes = 0;
  bool have_size = false, have_type = false;
  std::uint64_t width = 0, height = 1, points = 0;
  bool have_width = false, have_points = false;
  std::string line, data;
  int line_no = 0;
  while (data.empty() && std::getline(in, line)) {
    if (++line_no > 64) return bad(line_no, "no DATA line in the first 64 lines");
    // As PCL reads a header: only an empty line or one starting with '#' is
    // skipped; any other line that is not a keyword at column 0 (a line of
    // blanks, "\r" alone, an indented key) ends its header, fields unknown,
    // and its reader then dereferenced null.
    if (line.empty() || line[0] == '#') continue;
    if (line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == ' ' || line[0] == '\t' || line[0] == '\r')
      return bad(line_no, "a blank or indented line inside the header");
    std::istringstream ls(line);
    std::string key;
    ls >> key;
    std::vector<std::string> words;
    for (std::string w; ls >> w;) words.push_back(w);
    auto count_of = [&](const char* what) -> Status {
      if (fields == 0) return bad(line_no, std::string(what) + " before FIELDS");
      if (words.size() != fields) {
        return bad(line_no, std::string(what) + " lists " + std::to_string(words.size()) +
                                " entries for " + std::to_string(fields) + " fields");
      }
      return Status::Ok();
    };
    auto number = [&](const std::string& w, std::uint64_t max, std::uint64_t* out) {
      if (w.empty() || w.size() > 12 || w.find_first_not_of("0123456789") != std::string::npos)
        return false;
      *out = std::stoull(w);
      return *out <= max;
    };
    if (key == "VERSION") {
      continue;
    } else if (key == "FIELDS" || key == "COLUMNS") {
      if (words.empty() || fields != 0) return bad(line_no, "FIELDS must list the fields once");
      fields = words.size();
    } else if (key == "SIZE") {
      SOMKB_RETURN_IF_ERROR(count_of("SIZE"));
      for (const auto& w : words)
        if (w != "1" && w != "2" && w != "4" && w != "8")
          return bad(line_no, "SIZE must be 1, 2, 4 or 8 bytes, got '" + w + "'");
      have_size = true;
    } else if (key == "TYPE") {
      SOMKB_RETURN_IF_ERROR(count_of("TYPE"));
      for (const auto& w : words)
        if (w != "I" && w != "U" && w != "F")
          return bad(line_no, "TYPE must be I, U or F, got '" + w + "'");
      have_type = true;
    } else if (key == "COUNT") {
      SOMKB_RETURN_IF_ERROR(count_of("COUNT"));
      for (const auto& w : words) {
        std::uint64_t n = 0;
        if (!number(w, 1u << 20, &n) || n == 0)
          return bad(line_no, "COUNT must be a positive integer, got '" + w + "'");
      }
    } else if (key == "WIDTH" || key == "HEIGHT" || key == "POINTS") {
      std::uint64_t n = 0;
      if (words.size() != 1 || !number(words[0], std::uint64_t{1} << 32, &n))
        return bad(line_no, key + " must be one non-negative integer");
      if (key == "WIDTH") {
        width = n;
        have_width = true;
      } else if (key == "HEIGHT") {
        height = n;
      } else {
        points = n;
        have_points = true;
      }
    } else if (key == "VIEWPOINT") {
      if (words.size() != 7)
        return bad(line_no, "VIEWPOINT needs 7 numbers (tx ty tz qw qx qy qz)");
    } else if (key == "DATA") {
      if (words.size() != 1 ||
          (words[0] != "ascii" && words[0] != "binary" && words[0] != "binary_compressed"))
        return bad(line_no, "DATA must be ascii, binary or binary_compressed");
      data = words[0];
    } else {
      return bad(line_no, "unknown header line '" + key + "' (a PCD header before DATA)");
    }
  }
  if (data.empty()) return bad(0, "no DATA line: not a PCD header");
  // PCL goes on reading header lines after DATA (blank and '#' lines
  // skipped) while a line starts with a keyword: a data line such as
  // "COLUMNS-0.48 ..." redefined the fields and sent its reader past its
  // buffers. Data must not start with one.
  const std::streampos after_data = in.tellg();
  for (int n = 0; n < 64 && std::getline(in, line); ++n) {
    const size_t first = line.find_first_not_of("\t\r ");
    if (first == std::string::npos || line[first] == '#') continue;
    static const char* const kKeywords[] = {"VERSION",   "FIELDS", "COLUMNS", "SIZE",
                                            "TYPE",      "COUNT",  "WIDTH",   "HEIGHT",
                                            "VIEWPOINT", "POINTS", "DATA"};
    for (const char* k : kKeywords) {
      if (line.compare(first, std::strlen(k), k) == 0)
        return bad(0, std::string("data after DATA starts with the header keyword ") + k);
    }
    break;
  }
  in.clear();
  in.seekg(after_data);
  if (fields == 0 || !have_size || !have_type || !have_width)
    return bad(0, "the header needs FIELDS, SIZE, TYPE and WIDTH before DATA");
  // Re-read SIZE and COUNT for the bytes of a point (both were checked above).
  {
    in.clear();
    in.seekg(0);
    std::vector<std::uint64_t> sizes, counts;
    for (int n = 0; n < line_no && std::getline(in, line); ++n) {
      std::istringstream ls(line);
      std::string key;
      ls >> key;
      auto& into = key == "SIZE" ? sizes : counts;
      if (key != "SIZE" && key != "COUNT") continue;
      for (std::uint64_t v; ls >> v;) into.push_back(v);
    }
    if (counts.empty()) counts.assign(fields, 1);
    for (size_t i = 0; i < fields && i < sizes.size() && i < counts.size(); ++i) {
      point_bytes += sizes[i] * counts[i];
      values += counts[i];
    }
  }
  const std::uint64_t n = width * height;
  if (have_points && points != n) {
    return bad(0, "POINTS " + std::to_string(points) + " is not WIDTH x HEIGHT (" +
                      std::to_string(n) + ")");
  }
  const std::uint64_t data_at = static_cast<std::uint64_t>(in.tellg());
  const std::uint64_t left = file_size > data_at ? file_size - data_at : 0;
  // ascii: a value takes one character at least; binary: point_bytes each.
  if (data == "ascii" && n > 0 && (left == 0 || n > left / std::max<std::uint64_t>(1, values)))
    return bad(0, "declares " + std::to_string(n) + " points but holds " + std::to_string(left) +
                      " bytes of ascii data (truncated?)");
  if (data == "binary" && n * point_bytes > left)
    return bad(0, "declares " + std::to_string(n) + " points of " + std::to_string(point_bytes) +
                      " bytes but holds " + std::to_string(left) + " bytes (truncated?)");
  if (data == "binary_compressed") {
    std::uint32_t sizes[2] = {0, 0};
    in.clear();
    in.seekg(static_cast<std::streamoff>(data_at));
    if (left < 8 || !in.read(reinterpret_cast<char*>(sizes), 8))
      return bad(0, "binary_compressed data without its two sizes (truncated?)");
    if (sizes[0] > left - 8) return bad(0, "compressed data shorter than declared (truncated?)");
    if (sizes[1] != n * point_bytes) {
      return bad(0, "uncompressed size " + std::to_string(sizes[1]) + " is not " +
                        std::to_string(n) + " points of " + std::to_string(point_bytes) + " bytes");
    }
  }
  return Status::Ok();
}

}  // namespace

Result<View> LoadPcdView(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    return NotFoundError(path + ": PCD file missing; restore it or pass --skip-bad");
  }
  SOMKB_RETURN_IF_ERROR(CheckPcdHeader(path));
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
