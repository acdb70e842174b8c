// ROS map_server map files: a YAML file (image, resolution, origin [x, y, yaw], negate,
// occupied_thresh, free_thresh, mode trinary) beside a PGM (P5 or P2) or PNG image, row 0 of the
// image at the top (the map's largest y). Reading follows map_server's trinary interpretation:
// p = (255 - pixel) / 255 (or pixel / 255 with negate); p > occupied_thresh -> 100,
// p < free_thresh -> 0, otherwise -1. Writing follows map_saver: 0 occupied -> 0 (black),
// free -> 254, unknown -> 205, with occupied_thresh 0.65 and free_thresh 0.196.
// Errors (missing file, bad key, image that is not a PGM/PNG) throw core::ConfigError naming
// the file and the key or line.
#pragma once

#include <string>

#include "core/occupancy_grid.h"

namespace carbench::core {

// The most cells a map image may have (10^8: 500 m x 500 m at 0.05 m), checked before allocating.
inline constexpr long long kMaxMapCells = 100'000'000;

struct MapFileInfo {
  std::string image;  // as written in the YAML (relative to the YAML's folder)
  double occupied_thresh = 0.65;
  double free_thresh = 0.196;
  bool negate = false;
};

OccupancyGrid readMapYaml(const std::string& yaml_file, MapFileInfo* info = nullptr);

// Writes NAME.yaml and NAME.pgm (`base` without extension), each through a temporary file
// renamed into place.
void writeMapYaml(const OccupancyGrid& grid, const std::string& base);

// Grey-scale PNG of the grid (same colours as the PGM; row 0 at the top), through a temporary
// file renamed into place. `scale` > 1 repeats each cell scale x scale pixels.
void writeGridPng(const OccupancyGrid& grid, const std::string& file, int scale = 1);

// 8-bit grey or RGB PNG of a raw buffer (row 0 at the top), through a temporary file.
void writePng(const std::string& file, int width, int height, int channels, const unsigned char* pixels);

}  // namespace carbench::core
