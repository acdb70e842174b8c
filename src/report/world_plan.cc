#include "report/world_plan.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>

#include <fmt/format.h>

#include "core/angles.h"
#include "sim/mujoco_util.h"
#include "sim/world_geoms.h"

namespace carbench::report {

namespace {

using Vec3 = std::array<double, 3>;

// Convex hull (Andrew's monotone chain), counter-clockwise, no repeated first point.
std::vector<Point> convexHull(std::vector<Point> pts) {
  std::sort(pts.begin(), pts.end(), [](const Point& a, const Point& b) { return a.x < b.x || (a.x == b.x && a.y < b.y); });
  if (pts.size() < 3) return pts;
  auto cross = [](const Point& o, const Point& a, const Point& b) {
    return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
  };
  std::vector<Point> hull(2 * pts.size());
  std::size_t k = 0;
  for (const auto& p : pts) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], p) <= 0) --k;
    hull[k++] = p;
  }
  for (std::size_t i = pts.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(hull[k - 2], hull[k - 1], pts[i - 1]) <= 0) --k;
    hull[k++] = pts[i - 1];
  }
  hull.resize(k - 1);
  return hull;
}

std::string hexColour(const float* rgba, double scale = 1.0) {
  auto c = [&](int i) { return std::clamp(static_cast<int>(std::lround(rgba[i] * scale * 255.0)), 0, 255); };
  return fmt::format("#{:02x}{:02x}{:02x}", c(0), c(1), c(2));
}

}  // namespace

std::vector<Footprint> worldFootprints(const std::string& world_file) {
  const sim::ModelPtr m = sim::loadModelFile(world_file);
  const sim::DataPtr d(mj_makeData(m.get()));
  mj_forward(m.get(), d.get());
  std::vector<Footprint> out;
  for (int g = 0; g < m->ngeom; ++g) {
    const int type = m->geom_type[g];
    if (type != mjGEOM_BOX && type != mjGEOM_CYLINDER && type != mjGEOM_SPHERE && type != mjGEOM_CAPSULE &&
        type != mjGEOM_ELLIPSOID) {
      continue;
    }
    if (!sim::isObstacleGeom(m.get(), g, sim::MovingGeoms::kExclude)) continue;  // the plan shows the static world
    const double* c = d->geom_xpos + 3 * g;
    const double* R = d->geom_xmat + 9 * g;  // row-major; column j is the geom's local axis j
    const double* size = m->geom_size + 3 * g;
    auto world = [&](double lx, double ly, double lz) {
      return Vec3{c[0] + R[0] * lx + R[1] * ly + R[2] * lz, c[1] + R[3] * lx + R[4] * ly + R[5] * lz,
                  c[2] + R[6] * lx + R[7] * ly + R[8] * lz};
    };
    std::vector<Vec3> samples;
    Footprint fp;
    const char* name = mj_id2name(m.get(), mjOBJ_GEOM, g);
    fp.name = name != nullptr ? name : fmt::format("geom {}", g);
    fp.type = type == mjGEOM_BOX ? "box" : type == mjGEOM_CYLINDER ? "cylinder" : type == mjGEOM_SPHERE ? "sphere"
              : type == mjGEOM_CAPSULE ? "capsule" : "ellipsoid";
    const double axis_z = std::abs(R[8]);
    if (type == mjGEOM_BOX) {
      for (int i = 0; i < 8; ++i) {
        samples.push_back(world((i & 1 ? 1 : -1) * size[0], (i & 2 ? 1 : -1) * size[1], (i & 4 ? 1 : -1) * size[2]));
      }
    } else if (type == mjGEOM_SPHERE) {
      fp.centre = {c[0], c[1]};
      fp.radius = size[0];
      samples.push_back({c[0], c[1], c[2] + size[0]});
    } else if ((type == mjGEOM_CYLINDER || type == mjGEOM_CAPSULE) && axis_z > 0.999) {
      fp.centre = {c[0], c[1]};
      fp.radius = size[0];
      samples.push_back({c[0], c[1], c[2] + size[1] * axis_z + (type == mjGEOM_CAPSULE ? size[0] : 0.0)});
    } else {
      constexpr int kN = 24;
      for (int i = 0; i < kN; ++i) {
        const double a = 2 * core::kPi * i / kN;
        if (type == mjGEOM_CYLINDER) {
          for (double e : {-1.0, 1.0}) samples.push_back(world(size[0] * std::cos(a), size[0] * std::sin(a), e * size[1]));
        } else if (type == mjGEOM_CAPSULE) {
          // The footprint of a capsule: circles of its radius about its projected end points.
          for (double e : {-1.0, 1.0}) {
            const Vec3 end = world(0, 0, e * size[1]);
            samples.push_back({end[0] + size[0] * std::cos(a), end[1] + size[0] * std::sin(a), end[2] + size[0]});
          }
        } else {
          for (int j = 1; j < kN / 2; ++j) {
            const double b = core::kPi * j / (kN / 2) - core::kPi / 2;
            samples.push_back(world(size[0] * std::cos(b) * std::cos(a), size[1] * std::cos(b) * std::sin(a),
                                    size[2] * std::sin(b)));
          }
        }
      }
    }
    fp.top_z = -1e9;
    for (const auto& s : samples) fp.top_z = std::max(fp.top_z, s[2]);
    if (fp.top_z <= 0.002) continue;  // flat on the floor (a mat, a floor tile): not an obstacle
    if (fp.radius <= 0) {
      std::vector<Point> pts;
      for (const auto& s : samples) pts.push_back({s[0], s[1]});
      fp.polygon = convexHull(std::move(pts));
      if (fp.polygon.size() < 3) continue;
    }
    const int mat = m->geom_matid[g];
    fp.fill = hexColour(mat >= 0 ? m->mat_rgba + 4 * mat : m->geom_rgba + 4 * g);
    out.push_back(std::move(fp));
  }
  return out;
}

std::vector<Shape> footprintShapes(const std::vector<Footprint>& footprints) {
  std::vector<Shape> shapes;
  for (const auto& fp : footprints) {
    Shape s;
    s.polygon = fp.polygon;
    s.centre = fp.centre;
    s.radius = fp.radius;
    // Keep obstacles legible on white: lighten dark colours a little, outline everything darker.
    unsigned r = 0, g = 0, b = 0;
    if (std::sscanf(fp.fill.c_str(), "#%02x%02x%02x", &r, &g, &b) != 3) r = g = b = 0xb0;
    auto mix = [](unsigned v, double w) { return static_cast<int>(std::lround(v * (1 - w) + 255 * w)); };
    auto dark = [](unsigned v) { return static_cast<int>(std::lround(v * 0.55)); };
    s.fill = fmt::format("#{:02x}{:02x}{:02x}", mix(r, 0.15), mix(g, 0.15), mix(b, 0.15));
    s.stroke = fmt::format("#{:02x}{:02x}{:02x}", dark(r), dark(g), dark(b));
    s.tooltip = fmt::format("{} ({}, {:.2f} m high)", fp.name, fp.type, fp.top_z);
    shapes.push_back(std::move(s));
  }
  return shapes;
}

}  // namespace carbench::report
