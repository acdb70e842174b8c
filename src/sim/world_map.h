// The ground-truth occupancy map of a world: every obstacle geom (isObstacleGeom with
// MovingGeoms::kInclude: not the car, not the floor plane or height field) that intersects the height band [z_min_m, z_max_m] above the floor,
// rasterized into a core::OccupancyGrid at `resolution_m`. Cells are 100 where a geom covers the
// cell centre at some height in the band, 0 elsewhere inside the bounds (no unknown cells).
// Primitive geoms (box, cylinder, sphere, capsule, ellipsoid) are tested exactly at the cell
// centre; meshes by their bounding sphere's footprint ("conservative"). Used as the known map
// for AMCL and global planning, for map IoU scoring, and exported as a map_server map.
#pragma once

#include "core/occupancy_grid.h"
#include "sim/mujoco_util.h"

namespace carbench::sim {

struct WorldMapParams {
  double resolution_m = 0.05;
  double z_min_m = 0.02;   // ignore geoms lower than this (floor markings, thin mats)
  double z_max_m = 0.60;   // and higher than this (overhangs the car passes under)
  double margin_m = 0.5;   // free border added around the obstacles' bounds
};

// Computes the map from the compiled model at its initial configuration (mj_forward on a
// scratch mjData). The car's geoms (kCarGeomGroup) are skipped; movable bodies count where they
// start. Bounds: the obstacles' extent plus
// the margin, or [-5, 5]^2 m when the world has no obstacle.
core::OccupancyGrid worldOccupancyGrid(const mjModel* model, const WorldMapParams& params = {});

}  // namespace carbench::sim
