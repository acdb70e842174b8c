#include "render/overlays.h"

#include <cmath>

#include "core/angles.h"

namespace carbench::render {
namespace {

mjvGeom* nextGeom(mjvScene& scene) {
  if (scene.ngeom >= scene.maxgeom) return nullptr;
  mjvGeom* g = scene.geoms + scene.ngeom;
  return g;
}

void initDecor(mjvGeom* g, int type, const mjtNum* size, const mjtNum* pos, Rgba c) {
  const float rgba[4] = {c.r, c.g, c.b, c.a};
  mjv_initGeom(g, type, size, pos, nullptr, rgba);
  g->category = mjCAT_DECOR;
  g->objtype = mjOBJ_UNKNOWN;
  g->objid = -1;
  g->emission = 1.0f;  // full colour whatever the lighting
  g->specular = 0.0f;
  g->segid = -1;
}

bool addLine(mjvScene& scene, const Point3& a, const Point3& b, float width_px, Rgba c) {
  mjvGeom* g = nextGeom(scene);
  if (g == nullptr) return false;
  const double dx = b.x - a.x, dy = b.y - a.y, dz = b.z - a.z;
  if (dx * dx + dy * dy + dz * dz < 1e-12) return false;
  initDecor(g, mjGEOM_LINE, nullptr, nullptr, c);
  mjv_makeConnector(g, mjGEOM_LINE, width_px, a.x, a.y, a.z, b.x, b.y, b.z);
  ++scene.ngeom;
  return true;
}

}  // namespace

int addPolyline(mjvScene& scene, const std::vector<Point3>& points, float width_px, Rgba colour) {
  int n = 0;
  for (std::size_t i = 1; i < points.size(); ++i) n += addLine(scene, points[i - 1], points[i], width_px, colour) ? 1 : 0;
  return n;
}

int addRibbon(mjvScene& scene, const std::vector<Point3>& points, double half_width_m, Rgba colour) {
  int n = 0;
  for (std::size_t i = 1; i < points.size(); ++i) {
    const Point3& a = points[i - 1];
    const Point3& b = points[i];
    const double len = std::hypot(b.x - a.x, b.y - a.y);
    if (len < 1e-9) continue;
    mjvGeom* g = nextGeom(scene);
    if (g == nullptr) break;
    // Half a width longer at each end, so that the boxes of a bend overlap.
    const mjtNum size[3] = {0.5 * len + half_width_m, half_width_m, 0.0005};
    const mjtNum pos[3] = {0.5 * (a.x + b.x), 0.5 * (a.y + b.y), 0.5 * (a.z + b.z)};
    const double c = (b.x - a.x) / len, s = (b.y - a.y) / len;
    const double mat[9] = {c, -s, 0, s, c, 0, 0, 0, 1};
    initDecor(g, mjGEOM_BOX, size, pos, colour);
    for (int k = 0; k < 9; ++k) g->mat[k] = static_cast<float>(mat[k]);
    ++scene.ngeom;
    ++n;
  }
  return n;
}

int addRays(mjvScene& scene, const Point3& origin, const std::vector<Point3>& ends, float width_px, Rgba colour) {
  int n = 0;
  for (const auto& e : ends) n += addLine(scene, origin, e, width_px, colour) ? 1 : 0;
  return n;
}

int addMarkers(mjvScene& scene, const std::vector<Point3>& points, double half_m, Rgba colour) {
  int n = 0;
  const mjtNum size[3] = {half_m, half_m, half_m};
  for (const auto& p : points) {
    mjvGeom* g = nextGeom(scene);
    if (g == nullptr) break;
    const mjtNum pos[3] = {p.x, p.y, p.z};
    initDecor(g, mjGEOM_BOX, size, pos, colour);
    ++scene.ngeom;
    ++n;
  }
  return n;
}

int addSphere(mjvScene& scene, const Point3& centre, double radius_m, Rgba colour) {
  mjvGeom* g = nextGeom(scene);
  if (g == nullptr) return 0;
  const mjtNum size[3] = {radius_m, radius_m, radius_m};
  const mjtNum pos[3] = {centre.x, centre.y, centre.z};
  initDecor(g, mjGEOM_SPHERE, size, pos, colour);
  ++scene.ngeom;
  return 1;
}

std::vector<Point3> simplifyPolyline(const std::vector<Point3>& pts, double min_step, double max_step, double max_turn) {
  if (pts.size() <= 2) return pts;
  std::vector<Point3> out{pts.front()};
  double heading = 0.0;
  bool have_heading = false;
  for (std::size_t i = 1; i + 1 < pts.size(); ++i) {
    const Point3& a = out.back();
    const double dx = pts[i].x - a.x, dy = pts[i].y - a.y;
    const double d = std::hypot(dx, dy);
    if (d < min_step) continue;
    const double h = std::atan2(dy, dx);
    double turn = have_heading ? std::abs(std::remainder(h - heading, 2.0 * core::kPi)) : 0.0;
    // Keep the point before the turn grows too big, so the chord stays close to the line.
    if (d >= max_step || turn > max_turn) {
      out.push_back(pts[i]);
      heading = h;
      have_heading = true;
    } else if (!have_heading && d >= min_step) {
      heading = h;
      have_heading = true;
      out.push_back(pts[i]);
    }
  }
  out.push_back(pts.back());
  return out;
}

void Trail::add(double x, double y, double z) {
  head_ = Point3{x, y, z};
  if (!points_.empty()) {
    const auto& last = points_.back();
    if (std::hypot(x - last.x, y - last.y) < min_step_) return;
  }
  points_.push_back({x, y, z});
}

std::vector<Point3> Trail::withHead() const {
  std::vector<Point3> out = points_;
  if (head_ && (out.empty() || out.back().x != head_->x || out.back().y != head_->y)) out.push_back(*head_);
  return out;
}

}  // namespace carbench::render
