// Costmap for navigation: a static layer (an occupancy grid: the world's ground-truth map or a
// SLAM map) plus an obstacle layer marked from the latest lidar scan, with an exact Euclidean
// distance field to the nearest obstacle cell and an inflation cost that decays with that
// distance. MuJoCo-free: it sees core::OccupancyGrid and core::LaserScan only.
//
// Costs follow the costmap_2d convention: 254 lethal (an obstacle cell), 253 inscribed (the
// robot's inscribed circle centred here touches an obstacle), then
// 252 * exp(-cost_scaling_factor * (d - inscribed)) down to 0 at inflation_radius_m.
// Unknown cells of the static map count as free (the planner may explore them).
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "core/messages.h"
#include "core/occupancy_grid.h"
#include "core/params.h"
#include "core/se2.h"

namespace carbench::planning {

// The robot's outline in base_link: a rectangle (length x width, centred at offset_x_m ahead of
// base_link) or a circle of radius_m. safety_margin_m is added on every side for the local
// planner's collision checks.
enum class FootprintShape { kRectangle, kCircle };
inline constexpr core::EnumName<FootprintShape> kFootprintShapeNames[] = {{FootprintShape::kRectangle, "rectangle"},
                                                                         {FootprintShape::kCircle, "circle"}};

struct FootprintParams {
  FootprintShape shape = FootprintShape::kRectangle;
  double length_m = 0.20;
  double width_m = 0.17;
  double offset_x_m = 0.0;
  double radius_m = 0.13;
  double safety_margin_m = 0.02;

  template <class V>
  void visit(V& v) {
    v.choice("shape", shape, kFootprintShapeNames, "robot outline used for collision checks");
    v.num("length_m", length_m, {.unit = "m", .min = 0.02, .max = 5, .doc = "rectangle length along x"});
    v.num("width_m", width_m, {.unit = "m", .min = 0.02, .max = 5, .doc = "rectangle width along y"});
    v.num("offset_x_m", offset_x_m, {.unit = "m", .min = -2, .max = 2, .doc = "rectangle centre ahead of base_link"});
    v.num("radius_m", radius_m, {.unit = "m", .min = 0.01, .max = 3, .doc = "circle radius (shape \"circle\")"});
    v.num("safety_margin_m", safety_margin_m, {.unit = "m", .min = 0, .max = 1, .doc = "added on every side in collision checks"});
  }
  bool circle() const { return shape == FootprintShape::kCircle; }
  // The same outline without the safety margin (for exact clearances).
  FootprintParams bare() const {
    FootprintParams out = *this;
    out.safety_margin_m = 0;
    return out;
  }
  // Radius of the largest circle about base_link inside the outline (plus margin).
  double inscribedRadius() const;
  // Radius of the smallest circle about base_link containing the outline (plus margin).
  double circumscribedRadius() const;
};

struct CostmapParams {
  double resolution_m = 0.05;
  double inflation_radius_m = 0.8;
  double cost_scaling_factor = 6.0;
  double obstacle_range_m = 6.0;
  bool use_scan = true;
  bool scan_memory = false;

  template <class V>
  void visit(V& v) {
    v.num("resolution_m", resolution_m, {.unit = "m", .min = 0.01, .max = 0.5, .doc = "cell size of the costmap (the static map is rasterized at this size)"});
    v.num("inflation_radius_m", inflation_radius_m, {.unit = "m", .min = 0, .max = 5, .doc = "inflation cost falls to 0 at this distance from an obstacle"});
    v.num("cost_scaling_factor", cost_scaling_factor, {.unit = "1/m", .min = 0, .max = 100, .doc = "exponential decay rate of the inflation cost beyond the inscribed radius"});
    v.num("obstacle_range_m", obstacle_range_m, {.unit = "m", .min = 0.1, .max = 100, .doc = "scan returns farther than this are not marked"});
    v.flag("use_scan", use_scan, "mark live lidar returns in the obstacle layer (false: static map only)");
    v.flag("scan_memory", scan_memory, "keep scan obstacles until later beams pass through their cell (ray-trace clearing with evidence counts: a hit +3 up to 9, a pass -1) instead of replacing them with every scan; required when planner.use_static_map is false");
  }
};

class Costmap {
 public:
  static constexpr std::uint8_t kLethal = 254;
  static constexpr std::uint8_t kInscribed = 253;

  // `static_map` cells >= 65 are obstacles. `inscribed_radius_m` sets the inscribed cost band.
  Costmap(const core::OccupancyGrid& static_map, double inscribed_radius_m, const CostmapParams& params);

  // Replaces the obstacle layer with the returns of `scan`, taken with the laser at
  // `laser_pose` in the map frame, and recomputes distances and costs.
  void updateScan(const core::LaserScan& scan, const core::Pose2& laser_pose);
  // Replaces the obstacle layer with these map-frame points (e.g. scan returns already placed
  // with the pose at each beam's time).
  void updatePoints(const std::vector<std::pair<double, double>>& points);
  // One beam for updateRays: from the laser (ox, oy) to (x, y); `hit` marks the end cell.
  struct Ray {
    double ox, oy, x, y;
    bool hit;
  };
  // Scan memory (params.scan_memory): every cell a ray passes through (not its end cell) loses
  // one unit of evidence, the end cell of a hit gains 3 (at most 9); a cell is an obstacle while
  // its evidence is positive, so a hit survives two beams passing through it and a wall hit
  // scan after scan is not erased by the beams that graze it. Without memory it is
  // updatePoints() of the hits. Static cells are never changed.
  void updateRays(const std::vector<Ray>& rays);
  // Clears the obstacle layer (static map only).
  void clearScan();
  // Forgets the scan obstacles (and their scan memory) whose cell centres lie within radius_m
  // of (x, y), as move_base's clear-costmap recovery does; static cells stay.
  void clearScanWithin(double x, double y, double radius_m);

  const core::OccupancyGrid& grid() const { return grid_; }  // geometry (values unused)
  int width() const { return grid_.width; }
  int height() const { return grid_.height; }
  double resolution() const { return grid_.resolution; }
  bool inside(int cx, int cy) const { return grid_.inside(cx, cy); }
  bool obstacle(int cx, int cy) const { return obstacle_[grid_.index(cx, cy)] != 0; }
  // Distance (m) from the cell centre to the nearest obstacle cell centre; large when none.
  double distance(int cx, int cy) const { return distance_[grid_.index(cx, cy)]; }
  // Distance at a map point (nearest cell); 0 outside the map.
  double distanceAt(double x, double y) const;
  std::uint8_t cost(int cx, int cy) const { return cost_[grid_.index(cx, cy)]; }
  double inscribedRadius() const { return inscribed_; }

 private:
  void recompute();

  CostmapParams params_;
  double inscribed_;
  core::OccupancyGrid grid_;
  std::vector<std::uint8_t> static_, obstacle_;
  std::vector<float> distance_;
  std::vector<std::uint8_t> cost_;
  std::vector<int> scan_cells_;
  std::vector<std::int8_t> memory_;  // scan memory: evidence per cell (updateRays)
};

// Resamples `map` to `resolution_m` (a cell is occupied when the source cell under its centre
// is) and grows it, with free cells, so that every point in `include` is at least `margin_m`
// inside. The origin's yaw must be 0.
core::OccupancyGrid resampleAndExtend(const core::OccupancyGrid& map, double resolution_m,
                                      const std::vector<core::Pose2>& include, double margin_m);

// Exact squared Euclidean distance transform (in cells^2) of a binary grid: for every cell the
// squared distance to the nearest cell with `seed` != 0 (a large value when there is none).
std::vector<float> squaredDistanceTransform(const std::vector<std::uint8_t>& seed, int width, int height);

// Clearance (m) of the footprint at `pose` to the costmap's obstacle cells: the distance from
// the outline (without safety margin) to the nearest obstacle cell centre, minus half a cell
// diagonal, negative when an obstacle cell centre is inside. Exact for rectangles within
// `search_m` of the outline; capped at search_m.
double footprintClearance(const Costmap& costmap, const FootprintParams& footprint, const core::Pose2& pose,
                          double search_m = 0.3);

}  // namespace carbench::planning
