// ROS map_server maps as worlds: the occupied cells of a core::OccupancyGrid (value >= 65, the
// map_server trinary "occupied") are extruded into wall boxes on a floor plane. Runs of
// occupied cells in a row are merged, and identical runs in consecutive rows are stacked into
// one box, so a map's straight walls become a handful of geoms instead of one per cell. Unknown
// cells are free space (map_saver writes unknown outside the mapped area; the car never goes
// there in a sensible scenario). The map's origin (x, y, yaw) places the grid in the world frame.
//
// A scenario selects a map by giving world.file a .yaml path (or a name NAME when
// worlds/NAME.yaml exists and worlds/NAME.xml does not).
#pragma once

#include <string>
#include <vector>

#include "core/occupancy_grid.h"

namespace carbench::sim {

struct MapWorldOptions {
  double wall_height_m = 0.5;
  int occupied_threshold = 65;
  double floor_margin_m = 1.0;  // floor plane beyond the map's bounds
};

// One merged wall: cells [x0, x1] x [y0, y1] of the grid (inclusive).
struct CellBox {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
};

// The merged boxes, in a deterministic order (by first row, then column).
std::vector<CellBox> mergeOccupiedCells(const core::OccupancyGrid& grid, int occupied_threshold = 65);

// The world as MJCF text (a floor plane named "floor", walls named map_wall_<i>), without a car
// and without <option>, like the files in worlds/.
std::string mapWorldMjcf(const core::OccupancyGrid& grid, const std::string& name, const MapWorldOptions& options = {});

}  // namespace carbench::sim
