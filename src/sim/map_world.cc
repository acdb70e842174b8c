#include "sim/map_world.h"

#include <algorithm>
#include <cmath>
#include <map>

#include <fmt/format.h>

namespace carbench::sim {

std::vector<CellBox> mergeOccupiedCells(const core::OccupancyGrid& grid, int threshold) {
  std::vector<CellBox> done;
  std::map<std::pair<int, int>, CellBox> open;  // keyed by the run's (x0, x1)
  for (int y = 0; y <= grid.height; ++y) {
    std::map<std::pair<int, int>, CellBox> next;
    if (y < grid.height) {
      int x = 0;
      while (x < grid.width) {
        if (!grid.occupied(x, y, threshold)) {
          ++x;
          continue;
        }
        const int x0 = x;
        while (x < grid.width && grid.occupied(x, y, threshold)) ++x;
        const std::pair<int, int> key{x0, x - 1};
        auto it = open.find(key);
        if (it != open.end()) {
          CellBox b = it->second;
          b.y1 = y;
          next[key] = b;
          open.erase(it);
        } else {
          next[key] = CellBox{x0, y, x - 1, y};
        }
      }
    }
    for (const auto& [key, b] : open) done.push_back(b);  // runs that did not continue
    open = std::move(next);
  }
  std::sort(done.begin(), done.end(), [](const CellBox& a, const CellBox& b) { return a.y0 != b.y0 ? a.y0 < b.y0 : a.x0 < b.x0; });
  return done;
}

std::string mapWorldMjcf(const core::OccupancyGrid& g, const std::string& name, const MapWorldOptions& o) {
  const double c = std::cos(g.origin.yaw), s = std::sin(g.origin.yaw);
  auto toWorld = [&](double lx, double ly) { return std::pair{g.origin.x + c * lx - s * ly, g.origin.y + s * lx + c * ly}; };
  const double w = g.width * g.resolution, h = g.height * g.resolution;
  const auto [fx, fy] = toWorld(w / 2, h / 2);
  const double qw = std::cos(g.origin.yaw / 2), qz = std::sin(g.origin.yaw / 2);
  std::string out = fmt::format(R"(<!-- {}: generated from a map_server map ({} x {} cells at {} m); occupied cells extruded to {} m walls. -->
<mujoco model="{}">
  <asset>
    <texture name="map_grid" type="2d" builtin="checker" rgb1="0.82 0.82 0.8" rgb2="0.7 0.7 0.68" width="512" height="512"/>
    <material name="map_floor" texture="map_grid" texrepeat="{:.0f} {:.0f}" reflectance="0.05"/>
    <material name="map_wall" rgba="0.86 0.84 0.8 1"/>
  </asset>
  <worldbody>
    <light name="sun" pos="{:.4f} {:.4f} 10" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" pos="{:.6f} {:.6f} 0" quat="{:.9f} 0 0 {:.9f}" size="{:.6f} {:.6f} 0.1" material="map_floor"/>
)",
                                name, g.width, g.height, g.resolution, o.wall_height_m, name, std::max(1.0, std::round(w)),
                                std::max(1.0, std::round(h)), fx, fy, fx, fy, qw, qz, w / 2 + o.floor_margin_m,
                                h / 2 + o.floor_margin_m);
  const auto boxes = mergeOccupiedCells(g, o.occupied_threshold);
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    const CellBox& b = boxes[i];
    const double lx = (b.x0 + b.x1 + 1) * 0.5 * g.resolution, ly = (b.y0 + b.y1 + 1) * 0.5 * g.resolution;
    const auto [x, y] = toWorld(lx, ly);
    out += fmt::format(
        R"(    <geom name="map_wall_{}" type="box" pos="{:.6f} {:.6f} {:.6f}" quat="{:.9f} 0 0 {:.9f}" size="{:.6f} {:.6f} {:.6f}" material="map_wall"/>
)",
        i, x, y, o.wall_height_m / 2, qw, qz, (b.x1 - b.x0 + 1) * 0.5 * g.resolution, (b.y1 - b.y0 + 1) * 0.5 * g.resolution,
        o.wall_height_m / 2);
  }
  out += "  </worldbody>\n</mujoco>\n";
  return out;
}

}  // namespace carbench::sim
