// An occupancy grid as nav_msgs/OccupancyGrid holds it: row-major cells, row 0 at the origin's
// y, column 0 at the origin's x; values -1 unknown, 0 free .. 100 occupied. Shared by SLAM
// (mapping, AMCL), planning (costmaps) and the map_server files (core/map_io.h).
#pragma once

#include <cmath>
#include <cstdlib>
#include <cstdint>
#include <vector>

#include "core/se2.h"

namespace carbench::core {

struct OccupancyGrid {
  static constexpr std::int8_t kUnknown = -1;
  static constexpr std::int8_t kFree = 0;
  static constexpr std::int8_t kOccupied = 100;

  double resolution = 0.05;  // m per cell
  int width = 0;             // cells along x
  int height = 0;            // cells along y
  Pose2 origin;              // pose of cell (0, 0)'s lower-left corner in the map frame
  std::vector<std::int8_t> data;  // width * height, row-major (index = y * width + x)

  OccupancyGrid() = default;
  OccupancyGrid(int w, int h, double res, Pose2 org, std::int8_t fill = kUnknown)
      : resolution(res), width(w), height(h), origin(org), data(static_cast<std::size_t>(w) * h, fill) {}

  bool inside(int cx, int cy) const { return cx >= 0 && cy >= 0 && cx < width && cy < height; }
  std::size_t index(int cx, int cy) const { return static_cast<std::size_t>(cy) * width + cx; }
  std::int8_t at(int cx, int cy) const { return data[index(cx, cy)]; }
  std::int8_t& at(int cx, int cy) { return data[index(cx, cy)]; }

  // Map-frame point -> cell (may be outside; check with inside()). Honours the origin's yaw.
  void worldToCell(double x, double y, int* cx, int* cy) const {
    const double c = std::cos(origin.yaw), s = std::sin(origin.yaw);
    const double dx = x - origin.x, dy = y - origin.y;
    *cx = static_cast<int>(std::floor((c * dx + s * dy) / resolution));
    *cy = static_cast<int>(std::floor((-s * dx + c * dy) / resolution));
  }
  // Centre of a cell in the map frame.
  void cellToWorld(int cx, int cy, double* x, double* y) const {
    const double lx = (cx + 0.5) * resolution, ly = (cy + 0.5) * resolution;
    const double c = std::cos(origin.yaw), s = std::sin(origin.yaw);
    *x = origin.x + c * lx - s * ly;
    *y = origin.y + s * lx + c * ly;
  }
  bool occupied(int cx, int cy, int threshold = 65) const { return inside(cx, cy) && at(cx, cy) >= threshold; }
};

// Bresenham's line from cell (x0, y0) to cell (x1, y1): calls fn(x, y) for every cell on the
// way, the start included and the end cell excluded (the caller treats the end: a beam's hit).
template <class Fn>
void traceCells(int x0, int y0, int x1, int y1, Fn&& fn) {
  const int dx = std::abs(x1 - x0), dy = -std::abs(y1 - y0), sx = x0 < x1 ? 1 : -1, sy = y0 < y1 ? 1 : -1;
  int err = dx + dy, x = x0, y = y0;
  while (x != x1 || y != y1) {
    fn(x, y);
    const int e2 = 2 * err;
    if (e2 >= dy) {
      err += dy;
      x += sx;
    }
    if (e2 <= dx) {
      err += dx;
      y += sy;
    }
  }
}

}  // namespace carbench::core
