#include "sim/world_geoms.h"

#include <cmath>

namespace carbench::sim {

void geomHalfExtents(const mjModel* m, const mjData* d, int g, double e[3]) {
  const mjtNum* s = m->geom_size + 3 * g;
  double local[3];
  switch (m->geom_type[g]) {
    case mjGEOM_BOX: local[0] = s[0]; local[1] = s[1]; local[2] = s[2]; break;
    case mjGEOM_CYLINDER: local[0] = s[0]; local[1] = s[0]; local[2] = s[1]; break;
    case mjGEOM_CAPSULE: local[0] = s[0]; local[1] = s[0]; local[2] = s[1] + s[0]; break;
    case mjGEOM_ELLIPSOID: local[0] = s[0]; local[1] = s[1]; local[2] = s[2]; break;
    default: e[0] = e[1] = e[2] = m->geom_rbound[g]; return;  // spheres, meshes
  }
  const mjtNum* R = d->geom_xmat + 9 * g;
  for (int k = 0; k < 3; ++k) {
    e[k] = std::abs(R[3 * k]) * local[0] + std::abs(R[3 * k + 1]) * local[1] + std::abs(R[3 * k + 2]) * local[2];
  }
}

}  // namespace carbench::sim
