// SPDX-License-Identifier: BSD-3-Clause
//
// CARMEN log files: FLASER front-laser lines ("FLASER n r1..rn x y theta
// odom_x odom_y odom_theta ipc_timestamp host logger_timestamp") are read
// into LaserScans; ODOM, NEFF, PARAM and the other message types and '#'
// comments are counted and skipped. Gzip-compressed logs (.gz) are read as
// they are (zlib). By CARMEN convention the n beams span 180 degrees centred
// on the heading, beam 0 at -90 degrees; 180/181 beams are 1 degree apart,
// 360/361 half a degree, any other n spans 180 degrees evenly.
//
// Thread safety: free functions without shared state.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "somkb/base/result.h"
#include "somkb/cogmap/laser_doors.h"

namespace somkb::cogmap {

struct CarmenLog {
  std::vector<LaserScan> scans;  // FLASER lines in file order
  int odom_lines = 0;
  int other_lines = 0;    // other message types (NEFF, PARAM, ROBOTLASER1, ...)
  int comment_lines = 0;  // '#' lines and blank lines
};

// Ranges at or beyond this are taken as "no return" (the shared logs use
// 50 m and 81.9 m for it).
inline constexpr double kCarmenMaxRange = 40.0;

// Reads a CARMEN log; a malformed FLASER line gives an InvalidArgument naming
// path:line and the field; an unreadable file an IOError.
Result<CarmenLog> ReadCarmenLog(const std::string& path);

// Parses one FLASER line (without the trailing newline); `where` ("file:12")
// prefixes the error message.
Result<LaserScan> ParseFlaserLine(std::string_view line, const std::string& where);

// The FLASER line of `scan` (pose written as both the corrected and the odometry
// pose; "no return" as 81.91 m), without a newline.
std::string FormatFlaser(const LaserScan& scan);

// Beam spacing of an n-beam FLASER scan (see the header comment).
double CarmenAngleIncrement(int n);

}  // namespace somkb::cogmap
