// Overlays drawn into the 3D scene as MuJoCo user geoms (appended to mjvScene::geoms after
// mjv_updateScene): the reference path, the true and estimated trajectories so far, the lidar
// beams and hits, the lookahead point. Lines are mjGEOM_LINE (cheap in a software renderer),
// hits small boxes. When the scene is full, the remaining overlay geoms are dropped.
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <vector>

#include <mujoco/mujoco.h>

namespace carbench::render {

struct Point3 {
  double x = 0, y = 0, z = 0;
};

struct Rgba {
  float r, g, b, a;
};

// A polyline as line segments `width_px` wide, `z` above the floor. Returns geoms added.
int addPolyline(mjvScene& scene, const std::vector<Point3>& points, float width_px, Rgba colour);
// Segments from `origin` to each point. Returns geoms added.
int addRays(mjvScene& scene, const Point3& origin, const std::vector<Point3>& ends, float width_px, Rgba colour);
// Small cubes of half-size `half_m` at each point. Returns geoms added.
int addMarkers(mjvScene& scene, const std::vector<Point3>& points, double half_m, Rgba colour);
// One sphere of radius `radius_m`. Returns geoms added (0 or 1).
int addSphere(mjvScene& scene, const Point3& centre, double radius_m, Rgba colour);

// Keeps every point that is at least `min_step_m` from the last kept one (a trail that grows
// with distance travelled, not with time).
class Trail {
 public:
  explicit Trail(double min_step_m = 0.01) : min_step_(min_step_m) {}
  void add(double x, double y, double z);
  const std::vector<Point3>& points() const { return points_; }
  // The kept points plus the latest position, so the trail ends at the car.
  std::vector<Point3> withHead() const;

 private:
  double min_step_;
  std::vector<Point3> points_;
  std::optional<Point3> head_;
};

}  // namespace carbench::render
