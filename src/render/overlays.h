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
// A polyline as flat boxes `2 * half_width_m` wide and 1 mm thick lying at each point's z: a
// band with a width in metres (OSMesa's llvmpipe draws a line with the same pixels at width 2 and
// at width 10), so a line drawn on top of it leaves it showing on both sides.
int addRibbon(mjvScene& scene, const std::vector<Point3>& points, double half_width_m, Rgba colour);
// Segments from `origin` to each point. Returns geoms added.
int addRays(mjvScene& scene, const Point3& origin, const std::vector<Point3>& ends, float width_px, Rgba colour);
// Small cubes of half-size `half_m` at each point. Returns geoms added.
int addMarkers(mjvScene& scene, const std::vector<Point3>& points, double half_m, Rgba colour);
// One sphere of radius `radius_m`. Returns geoms added (0 or 1).
int addSphere(mjvScene& scene, const Point3& centre, double radius_m, Rgba colour);

// Fewer points for the same line: keeps a point when it is max_step_m from the last kept one,
// or at least min_step_m and the line has turned more than max_turn_rad since the last kept
// segment. The first and last points are always kept. A software renderer pays per geom, so
// the overlays draw straight stretches as one segment.
std::vector<Point3> simplifyPolyline(const std::vector<Point3>& points, double min_step_m = 0.03,
                                     double max_step_m = 1.0, double max_turn_rad = 0.05);

// Keeps every point that is at least `min_step_m` from the last kept one (a trail that grows
// with distance travelled, not with time).
class Trail {
 public:
  explicit Trail(double min_step_m = 0.01) : min_step_(min_step_m) {}
  void add(double x, double y, double z);
  const std::vector<Point3>& points() const { return points_; }
  // The kept points plus the latest position, so the trail ends at the car.
  std::vector<Point3> withHead() const;
  // withHead(), simplified for drawing (see simplifyPolyline).
  std::vector<Point3> forDrawing() const { return simplifyPolyline(withHead()); }

 private:
  double min_step_;
  std::vector<Point3> points_;
  std::optional<Point3> head_;
};

}  // namespace carbench::render
