// SPDX-License-Identifier: BSD-3-Clause
//
// Occupancy grid, place-graph drawing and a minimal PNG encoder over zlib.
#include "somkb/cogmap/map_image.h"

#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

namespace somkb::cogmap {
namespace {

struct Rgb {
  uint8_t r, g, b;
};

class Canvas {
 public:
  Canvas(int w, int h, std::vector<uint8_t>* px) : w_(w), h_(h), px_(px) {}
  void Put(int x, int y, Rgb c) {
    if (x < 0 || y < 0 || x >= w_ || y >= h_) return;
    uint8_t* p = &(*px_)[(static_cast<size_t>(y) * w_ + x) * 3];
    p[0] = c.r;
    p[1] = c.g;
    p[2] = c.b;
  }
  void Line(Eigen::Vector2i a, Eigen::Vector2i b, Rgb c, int thick = 1) {
    const int n = std::max(std::abs(b.x() - a.x()), std::abs(b.y() - a.y()));
    for (int k = 0; k <= n; ++k) {
      const double t = n == 0 ? 0 : static_cast<double>(k) / n;
      const int x = static_cast<int>(std::lround(a.x() + t * (b.x() - a.x())));
      const int y = static_cast<int>(std::lround(a.y() + t * (b.y() - a.y())));
      for (int dx = -(thick / 2); dx <= thick / 2; ++dx) {
        for (int dy = -(thick / 2); dy <= thick / 2; ++dy) Put(x + dx, y + dy, c);
      }
    }
  }
  void Disc(Eigen::Vector2i c, int r, Rgb col, Rgb rim = {0, 0, 0}) {
    for (int dy = -r; dy <= r; ++dy) {
      for (int dx = -r; dx <= r; ++dx) {
        const int d2 = dx * dx + dy * dy;
        if (d2 <= r * r) Put(c.x() + dx, c.y() + dy, d2 >= (r - 1) * (r - 1) ? rim : col);
      }
    }
  }
  void Triangle(Eigen::Vector2i c, int r, Rgb col) {
    for (int dy = -r; dy <= r; ++dy) {
      const int half = (dy + r) / 2;
      for (int dx = -half; dx <= half; ++dx) Put(c.x() + dx, c.y() + dy, col);
    }
  }

 private:
  int w_, h_;
  std::vector<uint8_t>* px_;
};

Rgb CategoryColour(const std::string& category) {
  static const std::map<std::string, Rgb> colours = {{"corridor", {250, 200, 40}},
                                                     {"office", {240, 120, 40}},
                                                     {"kitchen", {190, 60, 200}},
                                                     {"printer_room", {40, 180, 200}}};
  auto it = colours.find(category);
  return it == colours.end() ? Rgb{160, 160, 160} : it->second;
}

void PutBe32(std::vector<uint8_t>* out, uint32_t v) {
  out->push_back(v >> 24);
  out->push_back((v >> 16) & 0xff);
  out->push_back((v >> 8) & 0xff);
  out->push_back(v & 0xff);
}

void Chunk(std::vector<uint8_t>* out, const char* type, const std::vector<uint8_t>& data) {
  PutBe32(out, static_cast<uint32_t>(data.size()));
  const size_t start = out->size();
  out->insert(out->end(), type, type + 4);
  out->insert(out->end(), data.begin(), data.end());
  const uLong crc = crc32(0L, out->data() + start, static_cast<uInt>(out->size() - start));
  PutBe32(out, static_cast<uint32_t>(crc));
}

}  // namespace

OccupancyGrid OccupancyGrid::FromScans(const std::vector<LaserScan>& scans,
                                       double resolution,
                                       int max_cells,
                                       double max_beam) {
  OccupancyGrid g;
  Eigen::Vector2d lo(1e18, 1e18), hi(-1e18, -1e18);
  for (const LaserScan& s : scans) {
    for (size_t i = 0; i < s.ranges.size(); ++i) {
      if (!s.Valid(i) || s.ranges[i] > max_beam) continue;
      const Eigen::Vector2d p = s.pose.Apply(s.Point(i));
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    lo = lo.cwiseMin(Eigen::Vector2d(s.pose.x, s.pose.y));
    hi = hi.cwiseMax(Eigen::Vector2d(s.pose.x, s.pose.y));
  }
  if (scans.empty()) lo = hi = Eigen::Vector2d::Zero();
  lo -= Eigen::Vector2d(1, 1);
  hi += Eigen::Vector2d(1, 1);
  const double extent = std::max(hi.x() - lo.x(), hi.y() - lo.y());
  g.resolution_ = std::max(resolution, extent / max_cells);
  g.origin_ = lo;
  g.width_ = static_cast<int>(std::ceil((hi.x() - lo.x()) / g.resolution_));
  g.height_ = static_cast<int>(std::ceil((hi.y() - lo.y()) / g.resolution_));
  g.cells_.assign(static_cast<size_t>(g.width_) * g.height_, 0.0f);
  for (const LaserScan& s : scans) g.Integrate(s, max_beam);
  return g;
}

Eigen::Vector2i OccupancyGrid::Cell(const Eigen::Vector2d& p) const {
  return {static_cast<int>(std::floor((p.x() - origin_.x()) / resolution_)),
          height_ - 1 - static_cast<int>(std::floor((p.y() - origin_.y()) / resolution_))};
}

void OccupancyGrid::Integrate(const LaserScan& scan, double max_beam) {
  const Eigen::Vector2d o(scan.pose.x, scan.pose.y);
  for (size_t i = 0; i < scan.ranges.size(); ++i) {
    const bool hit = scan.Valid(i) && scan.ranges[i] <= max_beam;
    const double r = hit ? scan.ranges[i] : std::min<double>(max_beam, scan.max_range);
    const double a = scan.pose.theta + scan.Bearing(i);
    const Eigen::Vector2d d(std::cos(a), std::sin(a));
    const int steps = static_cast<int>(r / resolution_);
    for (int k = 0; k < steps; ++k) {
      const Eigen::Vector2i c = Cell(o + d * (k * resolution_));
      if (c.x() < 0 || c.y() < 0 || c.x() >= width_ || c.y() >= height_) break;
      float& v = cells_[static_cast<size_t>(c.y()) * width_ + c.x()];
      v = std::max(v - 0.2f, -5.0f);
    }
    if (hit) {
      const Eigen::Vector2i c = Cell(o + d * r);
      if (c.x() >= 0 && c.y() >= 0 && c.x() < width_ && c.y() < height_) {
        float& v = cells_[static_cast<size_t>(c.y()) * width_ + c.x()];
        v = std::min(v + 0.9f, 5.0f);
      }
    }
  }
}

std::vector<uint8_t> RenderPlaceGraph(const OccupancyGrid& grid, const CogMapper& mapper) {
  const int w = grid.width(), h = grid.height();
  std::vector<uint8_t> px(static_cast<size_t>(w) * h * 3);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const float v = grid.at(x, y);
      const uint8_t g = v > 0.5f ? 30 : v < -0.5f ? 255 : 200;
      uint8_t* p = &px[(static_cast<size_t>(y) * w + x) * 3];
      p[0] = p[1] = p[2] = g;
    }
  }
  Canvas c(w, h, &px);
  const int r = std::max(3, static_cast<int>(0.12 / grid.resolution()));
  // Place nodes linked to their doors.
  std::map<int, Eigen::Vector2i> node;
  for (const Place& p : mapper.places()) node[p.id] = grid.Cell(mapper.PlaceCentre(p.id));
  for (const Door& d : mapper.doors()) {
    for (int side = 0; side < 2; ++side) {
      if (d.places[side] >= 0 && node.count(d.places[side])) {
        c.Line(node[d.places[side]], grid.Cell(d.Centre()), {40, 70, 220}, 2);
      }
    }
  }
  // Objects in their place frames.
  for (const Place& p : mapper.places()) {
    for (const ObjectNode& o : p.objects) {
      c.Triangle(grid.Cell(p.reference.Apply(o.position.head<2>())), r, {30, 60, 230});
    }
  }
  for (const Door& d : mapper.doors()) {
    c.Line(grid.Cell(d.a), grid.Cell(d.b), {30, 170, 30}, 2);
    c.Disc(grid.Cell(d.a), r, {30, 200, 30});
    c.Disc(grid.Cell(d.b), r, {30, 200, 30});
  }
  // Place references (red) at the door end they were fixed at.
  for (const Place& p : mapper.places()) {
    c.Disc(grid.Cell(Eigen::Vector2d(p.reference.x, p.reference.y)), r, {220, 30, 30});
  }
  for (const Place& p : mapper.places()) c.Disc(node[p.id], 2 * r, CategoryColour(p.category));
  return px;
}

Status WritePng(const std::string& path, const std::vector<uint8_t>& rgb, int width, int height) {
  std::vector<uint8_t> raw;
  raw.reserve(static_cast<size_t>(height) * (width * 3 + 1));
  for (int y = 0; y < height; ++y) {
    raw.push_back(0);  // filter: none
    const uint8_t* row = &rgb[static_cast<size_t>(y) * width * 3];
    raw.insert(raw.end(), row, row + width * 3);
  }
  uLongf size = compressBound(raw.size());
  std::vector<uint8_t> z(size);
  if (compress2(z.data(), &size, raw.data(), raw.size(), 6) != Z_OK) {
    return InternalError(path + ": PNG compression failed");
  }
  z.resize(size);
  std::vector<uint8_t> png = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  std::vector<uint8_t> ihdr;
  PutBe32(&ihdr, width);
  PutBe32(&ihdr, height);
  ihdr.insert(ihdr.end(), {8, 2, 0, 0, 0});  // 8-bit RGB
  Chunk(&png, "IHDR", ihdr);
  Chunk(&png, "IDAT", z);
  Chunk(&png, "IEND", {});
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) return IOError(path + ": cannot write the PNG; check the folder exists");
  const bool ok = std::fwrite(png.data(), 1, png.size(), f) == png.size();
  if (std::fclose(f) != 0 || !ok) return IOError(path + ": write failed (disk full?)");
  return Status::Ok();
}

}  // namespace somkb::cogmap
