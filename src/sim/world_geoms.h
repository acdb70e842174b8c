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

// True when geom `g` of `m` can never move: its body is welded to the world body (no joint on
// the way up) and does not hang from a mocap body (mocap bodies have no joint, so body_weldid
// alone counts them as welded, yet they move wherever mocap_pos puts them).
inline bool isStaticGeom(const mjModel* m, int g) {
  const int body = m->geom_bodyid[g];
  return m->body_weldid[body] == 0 && m->body_mocapid[m->body_rootid[body]] < 0;
}

// True for geom `g` of `m` when it is an obstacle: not the car's (kCarGeomGroup), not the floor
// (a plane or height field), and with MovingGeoms::kExclude static (isStaticGeom).
inline bool isObstacleGeom(const mjModel* m, int g, MovingGeoms moving) {
  const int type = m->geom_type[g];
  if (m->geom_group[g] == kCarGeomGroup || type == mjGEOM_PLANE || type == mjGEOM_HFIELD) return false;
  return moving == MovingGeoms::kInclude || isStaticGeom(m, g);
}

// Half extents `e` of a world-aligned box around geom `g` as placed in `d` (centred on
// d->geom_xpos): the exact bounding box of a box, and of the box around a cylinder, capsule or
// ellipsoid (conservative); the bounding sphere (geom_rbound) for spheres, meshes and any other
// type. Planes and height fields have no useful bound (geom_rbound is 0 for an infinite plane).
void geomHalfExtents(const mjModel* m, const mjData* d, int g, double e[3]);

}  // namespace carbench::sim
