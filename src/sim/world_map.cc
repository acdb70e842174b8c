#include "sim/world_map.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.h"
#include "sim/world_geoms.h"

namespace carbench::sim {
namespace {

// The map is of the world at its initial configuration: a movable obstacle counts where it starts.
bool isObstacle(const mjModel* m, int g) { return isObstacleGeom(m, g, MovingGeoms::kInclude); }

// Is the world point q inside geom g (q given relative to the geom centre, in world axes)?
bool inside(const mjModel* m, const mjData* d, int g, const double q[3]) {
  const mjtNum* R = d->geom_xmat + 9 * g;  // row-major, columns are the geom axes
  const double p[3] = {R[0] * q[0] + R[3] * q[1] + R[6] * q[2], R[1] * q[0] + R[4] * q[1] + R[7] * q[2],
                       R[2] * q[0] + R[5] * q[1] + R[8] * q[2]};
  const mjtNum* s = m->geom_size + 3 * g;
  switch (m->geom_type[g]) {
    case mjGEOM_BOX:
      return std::abs(p[0]) <= s[0] && std::abs(p[1]) <= s[1] && std::abs(p[2]) <= s[2];
    case mjGEOM_SPHERE:
      return p[0] * p[0] + p[1] * p[1] + p[2] * p[2] <= s[0] * s[0];
    case mjGEOM_CYLINDER:
      return p[0] * p[0] + p[1] * p[1] <= s[0] * s[0] && std::abs(p[2]) <= s[1];
    case mjGEOM_CAPSULE: {
      const double z = std::clamp(p[2], -s[1], s[1]);
      return p[0] * p[0] + p[1] * p[1] + (p[2] - z) * (p[2] - z) <= s[0] * s[0];
    }
    case mjGEOM_ELLIPSOID:
      return (p[0] / s[0]) * (p[0] / s[0]) + (p[1] / s[1]) * (p[1] / s[1]) + (p[2] / s[2]) * (p[2] / s[2]) <= 1.0;
    default: {  // meshes and anything else: the bounding sphere (conservative)
      const double r = m->geom_rbound[g];
      return q[0] * q[0] + q[1] * q[1] + q[2] * q[2] <= r * r;
    }
  }
}

}  // namespace

core::OccupancyGrid worldOccupancyGrid(const mjModel* m, const WorldMapParams& params) {
  if (!(params.resolution_m > 0.0) || !(params.z_max_m > params.z_min_m) || params.margin_m < 0.0) {
    throw core::ConfigError("world map: need resolution_m > 0, z_max_m > z_min_m and margin_m >= 0");
  }
  DataPtr data(mj_makeData(m));
  mj_forward(m, data.get());
  const mjData* d = data.get();

  double lo[2] = {std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
  double hi[2] = {-lo[0], -lo[1]};
  for (int g = 0; g < m->ngeom; ++g) {
    if (!isObstacle(m, g)) continue;
    double e[3];
    geomHalfExtents(m, d, g, e);
    for (int k = 0; k < 2; ++k) {
      lo[k] = std::min(lo[k], d->geom_xpos[3 * g + k] - e[k]);
      hi[k] = std::max(hi[k], d->geom_xpos[3 * g + k] + e[k]);
    }
  }
  if (!(lo[0] <= hi[0])) {
    lo[0] = lo[1] = -5.0 + params.margin_m;
    hi[0] = hi[1] = 5.0 - params.margin_m;
  }
  const double res = params.resolution_m;
  const double x0 = std::floor((lo[0] - params.margin_m) / res) * res;
  const double y0 = std::floor((lo[1] - params.margin_m) / res) * res;
  const int width = static_cast<int>(std::ceil((hi[0] + params.margin_m - x0) / res));
  const int height = static_cast<int>(std::ceil((hi[1] + params.margin_m - y0) / res));
  if (static_cast<double>(width) * height > 1e8) {
    throw core::ConfigError("world map: the world is too large for the requested resolution (> 1e8 cells)");
  }
  core::OccupancyGrid grid(width, height, res, core::Pose2{x0, y0, 0.0}, core::OccupancyGrid::kFree);

  // Heights sampled in the band: at most half a cell apart.
  const int nz = std::max(2, static_cast<int>(std::ceil((params.z_max_m - params.z_min_m) / (0.5 * res))) + 1);
  for (int g = 0; g < m->ngeom; ++g) {
    if (!isObstacle(m, g)) continue;
    const double* c = d->geom_xpos + 3 * g;
    double e[3];
    geomHalfExtents(m, d, g, e);
    if (c[2] - e[2] > params.z_max_m || c[2] + e[2] < params.z_min_m) continue;
    int cx0, cy0, cx1, cy1;
    grid.worldToCell(c[0] - e[0], c[1] - e[1], &cx0, &cy0);
    grid.worldToCell(c[0] + e[0], c[1] + e[1], &cx1, &cy1);
    cx0 = std::max(cx0, 0);
    cy0 = std::max(cy0, 0);
    cx1 = std::min(cx1, width - 1);
    cy1 = std::min(cy1, height - 1);
    const double zlo = std::max(params.z_min_m, c[2] - e[2]), zhi = std::min(params.z_max_m, c[2] + e[2]);
    for (int cy = cy0; cy <= cy1; ++cy) {
      for (int cx = cx0; cx <= cx1; ++cx) {
        if (grid.at(cx, cy) == core::OccupancyGrid::kOccupied) continue;
        double x, y;
        grid.cellToWorld(cx, cy, &x, &y);
        for (int k = 0; k < nz; ++k) {
          const double z = zlo + (zhi - zlo) * k / (nz - 1);
          const double q[3] = {x - c[0], y - c[1], z - c[2]};
          if (inside(m, d, g, q)) {
            grid.at(cx, cy) = core::OccupancyGrid::kOccupied;
            break;
          }
        }
      }
    }
  }
  return grid;
}

}  // namespace carbench::sim
