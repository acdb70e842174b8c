// Occupancy grid mapping: log-odds per cell, each beam ray-traced (Bresenham) from the sensor
// to its end point; built from keyframe poses and their scans (after the pose graph, so the map
// shows the optimized trajectory). The result is a core::OccupancyGrid (map_server values).
#pragma once

#include <vector>

#include "core/occupancy_grid.h"
#include "slam/icp.h"

namespace carbench::slam {

struct GridMapParams {
  double resolution_m = 0.05;
  double log_odds_hit = 0.85;
  double log_odds_miss = -0.4;
  double log_odds_clamp = 5.0;
  double occupied_prob = 0.65;  // like map_server's occupied_thresh
  double free_prob = 0.196;     // like map_server's free_thresh
  double margin_m = 1.0;        // border around the mapped area
  template <class V>
  void visit(V& v) {
    v.num("resolution_m", resolution_m, {.unit = "m", .min = 0.005, .max = 2.0, .doc = "cell size"});
    v.num("log_odds_hit", log_odds_hit, {.unit = "", .min = 0.0, .max = 10.0, .doc = "added at a beam end"});
    v.num("log_odds_miss", log_odds_miss, {.unit = "", .min = -10.0, .max = 0.0, .doc = "added along a beam"});
    v.num("log_odds_clamp", log_odds_clamp, {.unit = "", .min = 0.1, .max = 100.0, .doc = "cells saturate at +-this"});
    v.num("occupied_prob", occupied_prob, {.unit = "", .min = 0.5, .max = 1.0, .doc = "probability above which a cell is occupied"});
    v.num("free_prob", free_prob, {.unit = "", .min = 0.0, .max = 0.5, .doc = "probability below which a cell is free"});
    v.num("margin_m", margin_m, {.unit = "m", .min = 0.0, .max = 100.0, .doc = "border around the mapped area"});
  }
};

struct MapScan {
  core::Pose2 pose;  // sensor pose in the map frame
  Points2 points;    // end points in the sensor frame
};

class GridMapper {
 public:
  explicit GridMapper(GridMapParams params) : params_(params) {}
  // Builds the grid over the bounding box of all scans.
  core::OccupancyGrid build(const std::vector<MapScan>& scans) const;
  // Integrates into an existing grid geometry (cells outside are ignored).
  core::OccupancyGrid build(const std::vector<MapScan>& scans, const core::OccupancyGrid& geometry) const;

 private:
  GridMapParams params_;
};

// Intersection over union of occupied cells (value >= threshold) over the cells the estimate has
// observed (known, free or occupied): `estimate` is sampled at the centres of `truth`'s cells,
// so a wall's unseen interior does not count. 0 when neither has an occupied cell.
double mapIou(const core::OccupancyGrid& estimate, const core::OccupancyGrid& truth, int threshold = 65);

}  // namespace carbench::slam
