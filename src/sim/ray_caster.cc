#include "sim/ray_caster.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "sim/mujoco_util.h"
#include "sim/world_geoms.h"

namespace carbench::sim {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// The per-type test mj_ray dispatches to.
double rayGeom(const mjModel* m, const mjData* d, int g, const mjtNum pnt[3], const mjtNum vec[3]) {
  switch (m->geom_type[g]) {
    case mjGEOM_MESH: return mj_rayMesh(m, d, g, pnt, vec);
    case mjGEOM_HFIELD: return mj_rayHfield(m, d, g, pnt, vec);
    default:
      return mju_rayGeom(d->geom_xpos + 3 * g, d->geom_xmat + 9 * g, m->geom_size + 3 * g, pnt, vec, m->geom_type[g]);
  }
}

// Types whose hits lie inside geomHalfExtents' box.
bool hasFootprint(int type) {
  return type == mjGEOM_BOX || type == mjGEOM_SPHERE || type == mjGEOM_CAPSULE || type == mjGEOM_CYLINDER ||
         type == mjGEOM_ELLIPSOID;
}

// The cell index of coordinate u (relative to the grid origin), clamped to [0, n).
int cellIndex(double u, double inv_cell, int n) {
  const double x = u * inv_cell;
  if (!(x > 0.0)) return 0;
  return x >= n ? n - 1 : static_cast<int>(x);  // truncation is floor for x > 0
}

// Ray parameter at which coordinate o + t v (inv = 1 / v) leaves cell i through the side it
// moves towards.
double cellExit(int i, double o, double v, double inv, double cell) {
  if (v == 0.0) return kInf;
  return ((i + (v > 0.0 ? 1 : 0)) * cell - o) * inv;
}

// Clips o + t v, t >= 0 (inv = 1 / v), to the slab [0, size]: narrows [t0, t1]; false when the
// ray misses it.
bool clipToSlab(double o, double v, double inv, double size, double* t0, double* t1) {
  if (v == 0.0) return o >= 0.0 && o <= size;
  double ta = -o * inv, tb = (size - o) * inv;
  if (ta > tb) std::swap(ta, tb);
  *t0 = std::max(*t0, ta);
  *t1 = std::min(*t1, tb);
  return *t0 <= *t1;
}

}  // namespace

RayCaster::RayCaster(const mjModel* m, const mjtByte geomgroup[mjNGROUP], int bodyexclude, RayCulling culling)
    : bodyexclude_(bodyexclude), culling_(culling) {
  std::copy(geomgroup, geomgroup + mjNGROUP, geomgroup_.begin());
  if (culling_ == RayCulling::kNone) return;
  sortGeoms(m);
  buildGrid();
  tested_.assign(footprints_.size(), 0);
}

// ray_eliminate of MuJoCo 2.2.2 with flg_static = 1, negated.
bool RayCaster::takesPart(const mjModel* m, int g) const {
  if (m->geom_bodyid[g] == bodyexclude_) return false;
  const int mat = m->geom_matid[g];
  const float alpha = mat < 0 ? m->geom_rgba[4 * g + 3] : m->mat_rgba[4 * mat + 3];
  if (alpha == 0.0f) return false;
  const int type = m->geom_type[g];
  if (type == mjGEOM_PLANE || type == mjGEOM_HFIELD) return true;
  return geomgroup_[std::clamp(m->geom_group[g], 0, mjNGROUP - 1)] != 0;
}

// Splits the geoms that take part into always_ and footprints_ (ascending ids).
void RayCaster::sortGeoms(const mjModel* m) {
  // Static geoms sit where mj_kinematics puts them at any qpos.
  DataPtr data(mj_makeData(m));
  mj_kinematics(m, data.get());
  for (int g = 0; g < m->ngeom; ++g) {
    if (!takesPart(m, g)) continue;
    if (!isStaticGeom(m, g) || !hasFootprint(m->geom_type[g])) {
      always_.push_back(g);
      continue;
    }
    double e[3];
    geomHalfExtents(m, data.get(), g, e);
    const double* c = data->geom_xpos + 3 * g;
    if (!std::isfinite(c[0] + c[1] + c[2] + e[0] + e[1] + e[2])) {  // no box to file it under
      always_.push_back(g);
      continue;
    }
    Footprint f{g, {}, {}};
    for (int k = 0; k < 3; ++k) {
      f.lo[k] = c[k] - e[k] - kFootprintMarginM;
      f.hi[k] = c[k] + e[k] + kFootprintMarginM;
    }
    footprints_.push_back(f);
  }
}

void RayCaster::buildGrid() {
  if (footprints_.empty()) return;
  double hi[2] = {-kInf, -kInf};
  origin_[0] = origin_[1] = kInf;
  for (const Footprint& f : footprints_) {
    for (int k = 0; k < 2; ++k) {
      origin_[k] = std::min(origin_[k], f.lo[k]);
      hi[k] = std::max(hi[k], f.hi[k]);
    }
  }
  const double w = hi[0] - origin_[0], h = hi[1] - origin_[1];
  cell_ = kCellSizeM;
  while (std::ceil(w / cell_) * std::ceil(h / cell_) > kMaxCells) cell_ *= 2;
  inv_cell_ = 1.0 / cell_;
  nx_ = std::max(1, static_cast<int>(std::ceil(w / cell_)));
  ny_ = std::max(1, static_cast<int>(std::ceil(h / cell_)));
  // Two passes over each footprint's cell rectangle: count, then fill (ascending per cell).
  cell_begin_.assign(static_cast<std::size_t>(nx_) * ny_ + 1, 0);
  for (int pass = 0; pass < 2; ++pass) {
    if (pass == 1) {
      for (std::size_t c = 1; c < cell_begin_.size(); ++c) cell_begin_[c] += cell_begin_[c - 1];
      cell_items_.resize(cell_begin_.back());
    }
    std::vector<int> fill(cell_begin_.begin(), cell_begin_.end() - 1);
    for (int i = 0; i < static_cast<int>(footprints_.size()); ++i) {
      const Footprint& f = footprints_[i];
      const int x0 = cellIndex(f.lo[0] - origin_[0], inv_cell_, nx_);
      const int x1 = cellIndex(f.hi[0] - origin_[0], inv_cell_, nx_);
      const int y0 = cellIndex(f.lo[1] - origin_[1], inv_cell_, ny_);
      const int y1 = cellIndex(f.hi[1] - origin_[1], inv_cell_, ny_);
      for (int iy = y0; iy <= y1; ++iy) {
        for (int ix = x0; ix <= x1; ++ix) {
          const int c = iy * nx_ + ix;
          if (pass == 0) ++cell_begin_[c + 1];
          else cell_items_[fill[c]++] = i;
        }
      }
    }
  }
}

double RayCaster::cast(const mjModel* m, const mjData* d, const mjtNum pnt[3], const mjtNum vec[3], int* geomid) {
  const double planar2 = vec[0] * vec[0] + vec[1] * vec[1];
  const double norm2 = planar2 + vec[2] * vec[2];
  // Near-vertical rays, and vectors mj_ray may reject (|vec| < mjMINVAL, NaN), go to mj_ray.
  if (culling_ == RayCulling::kNone || !(planar2 > kMinPlanarFraction * kMinPlanarFraction * norm2) ||
      !(norm2 >= 4 * mjMINVAL * mjMINVAL)) {
    return mj_ray(m, d, pnt, vec, geomgroup_.data(), 1, bodyexclude_, geomid);
  }
  Hit best;
  for (int g : always_) test(m, d, g, pnt, vec, &best);
  const double inv[3] = {1.0 / vec[0], 1.0 / vec[1], 1.0 / vec[2]};
  walkGrid(m, d, pnt, vec, inv, &best);
  *geomid = best.geom;
  return best.dist;
}

// Keeps the nearer hit; of two at the same distance the lower geom id, as mj_ray's loop does.
void RayCaster::test(const mjModel* m, const mjData* d, int g, const mjtNum pnt[3], const mjtNum vec[3],
                     Hit* best) const {
  const double dist = rayGeom(m, d, g, pnt, vec);
  if (dist >= 0 && (best->geom < 0 || dist < best->dist || (dist == best->dist && g < best->geom))) {
    best->dist = dist;
    best->geom = g;
  }
}

// Tests footprint f's geom unless the ray misses its box before the nearest hit so far (a
// hit lies inside the box, kFootprintMarginM from its faces, so rounding cannot hide it).
void RayCaster::testFootprint(const mjModel* m, const mjData* d, int f, const mjtNum pnt[3], const mjtNum vec[3],
                              const double inv[3], Hit* best) const {
  const Footprint& fp = footprints_[f];
  double t0 = 0.0, t1 = best->geom >= 0 ? best->dist : kInf;
  for (int k = 0; k < 3; ++k) {
    if (!clipToSlab(pnt[k] - fp.lo[k], vec[k], inv[k], fp.hi[k] - fp.lo[k], &t0, &t1)) return;
  }
  test(m, d, fp.geom, pnt, vec, best);
}

// A 2D DDA over the cells the ray's xy projection crosses, nearest first.
void RayCaster::walkGrid(const mjModel* m, const mjData* d, const mjtNum pnt[3], const mjtNum vec[3],
                         const double inv[3], Hit* best) {
  if (nx_ == 0) return;
  const double o[2] = {pnt[0] - origin_[0], pnt[1] - origin_[1]};
  const double size[2] = {nx_ * cell_, ny_ * cell_};
  double start[2] = {o[0], o[1]};
  // From outside the grid: start where the ray enters it.
  if (!(o[0] >= 0.0 && o[0] <= size[0] && o[1] >= 0.0 && o[1] <= size[1])) {
    double t0 = 0.0, t1 = kInf;
    if (!clipToSlab(o[0], vec[0], inv[0], size[0], &t0, &t1) || !clipToSlab(o[1], vec[1], inv[1], size[1], &t0, &t1)) {
      return;
    }
    start[0] += t0 * vec[0];
    start[1] += t0 * vec[1];
  }
  int ix = cellIndex(start[0], inv_cell_, nx_), iy = cellIndex(start[1], inv_cell_, ny_);
  const int sx = vec[0] > 0.0 ? 1 : -1, sy = vec[1] > 0.0 ? 1 : -1;
  double tx = cellExit(ix, o[0], vec[0], inv[0], cell_), ty = cellExit(iy, o[1], vec[1], inv[1], cell_);
  const double dtx = cell_ * std::abs(inv[0]), dty = cell_ * std::abs(inv[1]);  // inf along an axis
  // A hit at or before best->dist lies in a cell the ray enters no later (the walk's entry
  // parameters are exact to rounding, far below margin / |vec_xy|, which this slack exceeds).
  const double slack = kFootprintMarginM * std::min(std::abs(inv[0]), std::abs(inv[1]));
  nextStamp();
  while (true) {
    const int c = iy * nx_ + ix;
    for (int k = cell_begin_[c]; k < cell_begin_[c + 1]; ++k) {
      const int f = cell_items_[k];
      if (tested_[f] == stamp_) continue;
      tested_[f] = stamp_;
      testFootprint(m, d, f, pnt, vec, inv, best);
    }
    if (best->geom >= 0 && std::min(tx, ty) > best->dist + slack) return;
    if (tx <= ty) {
      ix += sx;
      if (ix < 0 || ix >= nx_) return;
      tx += dtx;
    } else {
      iy += sy;
      if (iy < 0 || iy >= ny_) return;
      ty += dty;
    }
  }
}

void RayCaster::nextStamp() {
  if (++stamp_ == 0) {
    std::fill(tested_.begin(), tested_.end(), 0u);
    stamp_ = 1;
  }
}

}  // namespace carbench::sim
