// Which geoms of a composed model (world + car) are the car and which are the world's obstacles:
// the one place that knows the convention. The car MJCF (car_params.cc) and the URDF import put
// every car geom in kCarGeomGroup and nothing else is in it.
#pragma once

#include <mujoco/mujoco.h>

namespace carbench::sim {

// The geom group of the car's own geoms; the lidar never hits it.
inline constexpr int kCarGeomGroup = 1;

// Whether geoms of bodies that can move (not welded to the world body) count as obstacles.
enum class MovingGeoms {
  kInclude,  // the world at its initial configuration, movable bodies where they start
  kExclude,  // the static world only
};

// True for geom `g` of `m` when it is an obstacle: not the car's (kCarGeomGroup), not the floor
// (a plane or height field), and with MovingGeoms::kExclude welded to the world body.
inline bool isObstacleGeom(const mjModel* m, int g, MovingGeoms moving) {
  const int type = m->geom_type[g];
  if (m->geom_group[g] == kCarGeomGroup || type == mjGEOM_PLANE || type == mjGEOM_HFIELD) return false;
  return moving == MovingGeoms::kInclude || m->body_weldid[m->geom_bodyid[g]] == 0;
}

}  // namespace carbench::sim
