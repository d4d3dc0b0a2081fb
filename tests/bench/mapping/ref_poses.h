// Reference poses of a real capture (../shared/data/mrpt_pbmap/poses.txt:
// "index m00 m01 ... m33" a line, '#' comments), shared by the figure drivers.
#pragma once

#include <Eigen/Geometry>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

namespace somkb::mapping::bench {

// The poses in file order; lines that are not an index and 16 numbers are passed over.
inline std::vector<Eigen::Isometry3d> ReadRefPoses(const std::string& path) {
  std::vector<Eigen::Isometry3d> ref;
  std::FILE* f = std::fopen(path.c_str(), "r");
  char line[1024];
  while (f && std::fgets(line, sizeof line, f)) {
    if (line[0] == '#') continue;
    double v[17];
    int got = 0;
    char* p = line;
    for (; got < 17; ++got) {
      char* end = nullptr;
      v[got] = std::strtod(p, &end);
      if (end == p) break;
      p = end;
    }
    if (got != 17) continue;
    Eigen::Matrix4d m;
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) m(r, c) = v[1 + 4 * r + c];
    Eigen::Isometry3d t;
    t.matrix() = m;
    ref.push_back(t);
  }
  if (f) std::fclose(f);
  return ref;
}

}  // namespace somkb::mapping::bench
