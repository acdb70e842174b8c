// Ray casting for the lidar: the answer of
//   mj_ray(m, d, pnt, vec, geomgroup, /*flg_static=*/1, bodyexclude, &geomid)
// bit for bit (distance and geom), found without testing every geom for every ray.
//
// mj_ray (MuJoCo 2.2.2) loops over all geoms of the model. A RayCaster built once per run keeps
// a uniform grid over the xy plane (cells of kCellSizeM, doubled until at most kMaxCells cover
// the world) holding the footprints of the static geoms (isStaticGeom: welded to the world body,
// not mocap) that it can bound: boxes, spheres, capsules, cylinders, ellipsoids. A footprint is
// the geom's world-aligned bounding box (geomHalfExtents) grown by kFootprintMarginM on every
// side; it is filed under every cell its xy extent overlaps. Per ray the caster tests
//   1. every geom the grid cannot cull: planes, height fields, meshes (a grazing ray's computed
//      distance to a mesh triangle can be far off the triangle, so no box bounds its hits), and
//      every geom of a moving body (the car, pushable obstacles), then
//   2. walking the grid cells the ray's xy projection passes through, nearest first (a 2D DDA),
//      each footprint once, the geoms whose 3D footprint box the ray enters before the nearest
//      hit so far; the walk stops at the first cell that starts beyond that hit (plus the
//      margin's worth of ray).
// Every candidate is tested exactly with the function mj_ray uses for its type (mju_rayGeom,
// mj_rayMesh, mj_rayHfield) on the live mjData, and the nearest hit wins with mj_ray's tie rule
// (equal distances: the lower geom id). Nothing the grid skips can be hit at or before the
// result: a primitive's hit point lies inside its bounding box, to rounding far below the
// margin, so inside its footprint, whose cells the walk reaches unless a nearer hit ended it. A
// ray whose xy direction is tiny (|vec_xy| <= kMinPlanarFraction |vec|: near vertical, e.g. a
// strongly tilted car) is handed to mj_ray itself, as is a vector mj_ray might reject.
//
// Which geoms take part follows mj_ray 2.2.2 exactly (tests/sim/test_ray_caster.cc checks each
// rule against mj_ray): not on `bodyexclude` (that body only, not its children), not invisible
// (rgba alpha 0 without a material, or a material with alpha 0), and in a group enabled in
// `geomgroup` (clamped to 0 .. mjNGROUP-1) unless it is a plane or a height field, which take
// part whatever their group. flg_static is always 1 (the world's own geoms are hit).
//
// Static geoms must stay where they were at construction (their positions come from
// mj_kinematics on the model's qpos0); anything that moves must be on a joint or be mocap.
// Memory is per caster; cast() allocates nothing. Not thread safe (cast() marks tested geoms).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <mujoco/mujoco.h>

namespace carbench::sim {

enum class RayCulling {
  kGrid,  // the grid above
  kNone,  // plain mj_ray on every ray (the reference the grid is tested against)
};

class RayCaster {
 public:
  // Grows each footprint on every side: covers the rounding of a computed hit point, at worst
  // about 1e-8 of its distance (a ray grazing a round geom), to beyond a kilometre.
  static constexpr double kFootprintMarginM = 1e-3;
  // Edge of a grid cell, doubled while the world would need more than kMaxCells.
  static constexpr double kCellSizeM = 0.5;
  static constexpr int kMaxCells = 1 << 18;
  // Rays with |vec_xy| <= kMinPlanarFraction |vec| go to mj_ray.
  static constexpr double kMinPlanarFraction = 1e-6;

  RayCaster(const mjModel* m, const mjtByte geomgroup[mjNGROUP], int bodyexclude,
            RayCulling culling = RayCulling::kGrid);

  // mj_ray's distance along `vec` (in units of |vec|) to the nearest geom, or -1 with
  // *geomid = -1 when there is none. `m` is the model the caster was built for.
  double cast(const mjModel* m, const mjData* d, const mjtNum pnt[3], const mjtNum vec[3], int* geomid);

  // Geoms tested on every ray (ascending ids) and geoms held in the grid.
  const std::vector<int>& alwaysTested() const { return always_; }
  int gridGeomCount() const { return static_cast<int>(footprints_.size()); }

 private:
  struct Hit {
    double dist = -1.0;
    int geom = -1;
  };
  // A grid geom and its world-aligned bounding box, grown by kFootprintMarginM.
  struct Footprint {
    int geom;
    double lo[3], hi[3];
  };

  bool takesPart(const mjModel* m, int g) const;
  void sortGeoms(const mjModel* m);
  void buildGrid();
  void test(const mjModel* m, const mjData* d, int g, const mjtNum pnt[3], const mjtNum vec[3], Hit* best) const;
  void testFootprint(const mjModel* m, const mjData* d, int f, const mjtNum pnt[3], const mjtNum vec[3],
                     const double inv[3], Hit* best) const;
  void walkGrid(const mjModel* m, const mjData* d, const mjtNum pnt[3], const mjtNum vec[3], const double inv[3],
                Hit* best);
  void nextStamp();

  std::array<mjtByte, mjNGROUP> geomgroup_;
  int bodyexclude_;
  RayCulling culling_;
  std::vector<int> always_;
  // The grid: cells [0, nx) x [0, ny) of cell_ metres from origin_; cell (ix, iy) holds the
  // footprints cell_items_[cell_begin_[c] .. cell_begin_[c + 1]) with c = iy * nx_ + ix, in
  // ascending geom order.
  std::vector<Footprint> footprints_;
  double origin_[2] = {0.0, 0.0};
  double cell_ = kCellSizeM, inv_cell_ = 1.0 / kCellSizeM;
  int nx_ = 0, ny_ = 0;
  std::vector<int> cell_begin_, cell_items_;
  // tested_[f] == stamp_: footprint f was looked at on the current ray already.
  std::vector<std::uint32_t> tested_;
  std::uint32_t stamp_ = 0;
};

}  // namespace carbench::sim
