// SPDX-License-Identifier: BSD-3-Clause
//
// CARMEN log reader and FLASER writer.
#include "somkb/cogmap/carmen_log.h"

#include <zlib.h>

#include <charconv>
#include <cstdio>
#include <memory>
#include <numbers>

namespace somkb::cogmap {
namespace {

// Splits on spaces and tabs.
std::vector<std::string_view> Fields(std::string_view line) {
  std::vector<std::string_view> out;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    size_t j = i;
    while (j < line.size() && line[j] != ' ' && line[j] != '\t' && line[j] != '\r') ++j;
    if (j > i) out.push_back(line.substr(i, j - i));
    i = j;
  }
  return out;
}

bool ToDouble(std::string_view s, double* out) {
  const char* end = s.data() + s.size();
  auto [p, ec] = std::from_chars(s.data(), end, *out);
  return ec == std::errc() && p == end;
}

}  // namespace

double CarmenAngleIncrement(int n) {
  if (n == 180 || n == 181) return std::numbers::pi / 180;
  if (n == 360 || n == 361) return std::numbers::pi / 360;
  return n > 1 ? std::numbers::pi / (n - 1) : 0.0;
}

Result<LaserScan> ParseFlaserLine(std::string_view line, const std::string& where) {
  const std::vector<std::string_view> f = Fields(line);
  if (f.empty() || f[0] != "FLASER") {
    return InvalidArgumentError(where + ": not a FLASER line");
  }
  double n_value = 0;
  if (f.size() < 2 || !ToDouble(f[1], &n_value) || n_value < 1 || n_value > 100000 ||
      n_value != static_cast<int>(n_value)) {
    return InvalidArgumentError(where +
                                ": FLASER field 2 (number of beams) must be a positive "
                                "integer; fix or delete the line");
  }
  const int n = static_cast<int>(n_value);
  // n ranges, then x y theta odom_x odom_y odom_theta ipc_timestamp (host and
  // logger_timestamp optional).
  if (static_cast<int>(f.size()) < 2 + n + 7) {
    return InvalidArgumentError(where + ": FLASER with " + std::to_string(n) + " beams needs " +
                                std::to_string(2 + n + 7) + " fields, found " +
                                std::to_string(f.size()) + "; the line is truncated");
  }
  LaserScan scan;
  scan.ranges.resize(n);
  for (int i = 0; i < n; ++i) {
    double r = 0;
    if (!ToDouble(f[2 + i], &r)) {
      return InvalidArgumentError(where + ": FLASER range " + std::to_string(i + 1) + " ('" +
                                  std::string(f[2 + i]) + "') is not a number");
    }
    scan.ranges[i] = static_cast<float>(r);
  }
  double v[7];
  static const char* kNames[] = {"x",      "y",          "theta",        "odom_x",
                                 "odom_y", "odom_theta", "ipc_timestamp"};
  for (int k = 0; k < 7; ++k) {
    if (!ToDouble(f[2 + n + k], &v[k])) {
      return InvalidArgumentError(where + ": FLASER field " + kNames[k] + " ('" +
                                  std::string(f[2 + n + k]) + "') is not a number");
    }
  }
  scan.pose = {v[0], v[1], v[2]};
  scan.timestamp = v[6];
  scan.angle_increment = CarmenAngleIncrement(n);
  scan.angle_min = -std::numbers::pi / 2;
  scan.max_range = kCarmenMaxRange;
  return scan;
}

Result<CarmenLog> ReadCarmenLog(const std::string& path) {
  std::unique_ptr<gzFile_s, int (*)(gzFile)> file(gzopen(path.c_str(), "rb"), gzclose);
  if (!file) {
    return IOError(path + ": cannot open the CARMEN log; check the path and its permissions");
  }
  gzbuffer(file.get(), 1 << 16);
  CarmenLog log;
  std::string line;
  char buf[1 << 14];
  int line_no = 0;
  bool eof = false;
  while (!eof) {
    line.clear();
    bool got = false;
    while (gzgets(file.get(), buf, sizeof buf) != nullptr) {
      got = true;
      line += buf;
      if (!line.empty() && line.back() == '\n') break;
    }
    if (!got) {
      int err = Z_OK;
      const char* msg = gzerror(file.get(), &err);
      if (err != Z_OK && err != Z_STREAM_END) {
        return IOError(path + ":" + std::to_string(line_no + 1) + ": read error (" + msg +
                       "); the file is damaged or truncated");
      }
      eof = true;
      continue;
    }
    ++line_no;
    while (!line.empty() && (line.back() == '\n' || line.back() == '\r')) line.pop_back();
    const size_t start = line.find_first_not_of(" \t");
    if (start == std::string::npos || line[start] == '#') {
      ++log.comment_lines;
      continue;
    }
    const std::string_view body = std::string_view(line).substr(start);
    if (body.starts_with("FLASER ") || body == "FLASER") {
      Result<LaserScan> scan = ParseFlaserLine(body, path + ":" + std::to_string(line_no));
      if (!scan.ok()) return scan.status();
      log.scans.push_back(std::move(*scan));
    } else if (body.starts_with("ODOM")) {
      ++log.odom_lines;
    } else {
      ++log.other_lines;
    }
  }
  return log;
}

std::string FormatFlaser(const LaserScan& scan) {
  std::string out = "FLASER " + std::to_string(scan.ranges.size());
  char buf[64];
  for (size_t i = 0; i < scan.ranges.size(); ++i) {
    std::snprintf(buf, sizeof buf, " %.3f", scan.Valid(i) ? scan.ranges[i] : 81.91);
    out += buf;
  }
  for (int k = 0; k < 2; ++k) {
    std::snprintf(buf, sizeof buf, " %.6f %.6f %.6f", scan.pose.x, scan.pose.y, scan.pose.theta);
    out += buf;
  }
  std::snprintf(buf, sizeof buf, " %.6f somkb-sim %.6f", scan.timestamp, scan.timestamp);
  out += buf;
  return out;
}

}  // namespace somkb::cogmap
