#include "sim/world_gen.h"

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <filesystem>

#include <fmt/format.h>

#include "core/error.h"
#include "core/random.h"
#include "sim/world.h"

namespace carbench::sim {
namespace {

namespace fs = std::filesystem;

std::string num(double v) { return v == 0.0 ? "0" : fmt::format("{:.6g}", v); }

std::string header(const std::string& model, const std::string& comment, double floor_half) {
  return fmt::format(R"(<!-- {} -->
<mujoco model="{}">
  <compiler angle="radian"/>
  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.78 0.76 0.72" rgb2="0.7 0.68 0.64" width="512" height="512"/>
    <material name="floor" texture="grid" texrepeat="{} {}" reflectance="0.05"/>
    <material name="wall" rgba="0.85 0.84 0.8 1"/>
    <material name="obstacle" rgba="0.55 0.45 0.35 1"/>
  </asset>
  <worldbody>
    <light name="sun" pos="0 0 10" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" pos="0 0 0" size="{} {} 0.1" material="floor"/>
)",
                     comment, model, num(floor_half), num(floor_half), num(floor_half), num(floor_half));
}

std::string sites(const core::Pose2& start, const core::Pose2& goal) {
  auto site = [](const char* name, const core::Pose2& p, const char* rgba) {
    return fmt::format(R"(    <site name="{}" pos="{} {} 0.01" euler="0 0 {}" size="0.1" rgba="{}" group="3"/>
)",
                       name, num(p.x), num(p.y), num(p.yaw), rgba);
  };
  return site("start", start, "0.2 0.8 0.2 0.5") + site("goal", goal, "0.9 0.2 0.2 0.5");
}

const char* kFooter = "  </worldbody>\n</mujoco>\n";

std::string box(const std::string& name, double x0, double y0, double x1, double y1, double t, double h, const char* mat) {
  const double len = std::hypot(x1 - x0, y1 - y0);
  const double yaw = std::atan2(y1 - y0, x1 - x0);
  return fmt::format(R"(    <geom name="{}" type="box" pos="{} {} {}" size="{} {} {}" euler="0 0 {}" material="{}"/>
)",
                     name, num(0.5 * (x0 + x1)), num(0.5 * (y0 + y1)), num(h / 2), num(len / 2), num(t / 2), num(h / 2),
                     num(yaw), mat);
}

// A cylinder of `length` centred at height z.
std::string cylinderAt(const std::string& name, double x, double y, double z, double r, double length, const char* mat) {
  return fmt::format(R"(    <geom name="{}" type="cylinder" pos="{} {} {}" size="{} {}" material="{}"/>
)",
                     name, num(x), num(y), num(z), num(r), num(length / 2), mat);
}

// A cylinder of height h standing on the floor.
std::string cylinder(const std::string& name, double x, double y, double r, double h, const char* mat) {
  return cylinderAt(name, x, y, h / 2, r, h, mat);
}

std::uint64_t parseIndex(const std::string& name, const std::string& text, const std::string& source) {
  std::uint64_t v = 0;
  const auto* end = text.data() + text.size();
  const auto r = std::from_chars(text.data(), end, v);
  if (text.empty() || r.ec != std::errc() || r.ptr != end) {
    throw core::ConfigError(fmt::format("{}: world.file = \"{}\": expected a non-negative integer after ':'", source, name));
  }
  return v;
}

GeneratedWorld corridor(std::uint64_t seed, const WorldGenParams& p) {
  core::RandomStream rng(seed, "world.corridor");
  // Centre line vertices with the free width at each.
  std::vector<double> vx{-0.75, 1.0, 2.0}, vy{0, 0, 0}, vw{p.corridor_entry_width_m, p.corridor_entry_width_m, p.corridor_width_m};
  double heading = 0.0, x = 2.0, y = 0.0;
  for (int i = 0; i < p.corridor_segments; ++i) {
    if (i > 0) heading += rng.uniform(-p.corridor_max_bend_rad, p.corridor_max_bend_rad);
    const double len = p.corridor_segment_length_m * rng.uniform(0.75, 1.25);
    x += len * std::cos(heading);
    y += len * std::sin(heading);
    vx.push_back(x);
    vy.push_back(y);
    vw.push_back(p.corridor_width_m);
  }
  // The last segment continues 1 m past the goal (open end).
  const double gx = x - 1.0 * std::cos(heading), gy = y - 1.0 * std::sin(heading);
  const std::size_t n = vx.size();
  const double t = p.wall_thickness_m, h = p.wall_height_m;
  std::string body;
  for (int side = -1; side <= 1; side += 2) {
    std::vector<double> ox(n), oy(n);
    for (std::size_t i = 0; i < n; ++i) {
      // Miter offset of the wall's centre line at free half-width + half thickness.
      const std::size_t a = i == 0 ? 0 : i - 1, b = i + 1 < n ? i + 1 : n - 1;
      const double h0 = std::atan2(vy[i] - vy[a], vx[i] - vx[a]), h1 = std::atan2(vy[b] - vy[i], vx[b] - vx[i]);
      const double ha = i == 0 ? h1 : h0, hb = i + 1 < n ? h1 : h0;
      const double nx0 = -std::sin(ha), ny0 = std::cos(ha), nx1 = -std::sin(hb), ny1 = std::cos(hb);
      const double d = side * (vw[i] / 2 + t / 2);
      const double dot = 1.0 + nx0 * nx1 + ny0 * ny1;
      ox[i] = vx[i] + d * (nx0 + nx1) / dot;
      oy[i] = vy[i] + d * (ny0 + ny1) / dot;
    }
    for (std::size_t i = 0; i + 1 < n; ++i) {
      body += box(fmt::format("wall_{}_{}", side < 0 ? "right" : "left", i), ox[i], oy[i], ox[i + 1], oy[i + 1], t, h, "wall");
      if (i > 0) body += cylinder(fmt::format("joint_{}_{}", side < 0 ? "right" : "left", i), ox[i], oy[i], t / 2, h, "wall");
    }
  }
  // Closed behind the start.
  const double back = vw[0] / 2 + t;
  body += box("wall_back", vx[0] - t / 2, -back, vx[0] - t / 2, back, t, h, "wall");
  GeneratedWorld w;
  w.start = {0, 0, 0};
  w.goal = {gx, gy, heading};
  double extent = 0;
  for (std::size_t i = 0; i < n; ++i) extent = std::max({extent, std::abs(vx[i]), std::abs(vy[i])});
  w.mjcf = header("corridor", fmt::format("generated by carbench: corridor:{} narrowing from {} m to {} m over {} segments", seed,
                                          num(p.corridor_entry_width_m), num(p.corridor_width_m), p.corridor_segments),
                  extent + 3) +
           body + sites(w.start, w.goal) + kFooter;
  return w;
}

GeneratedWorld clutter(std::uint64_t seed, const WorldGenParams& p) {
  core::RandomStream rng(seed, "world.clutter");
  const double L = p.clutter_length_m, W = p.clutter_width_m, t = p.wall_thickness_m, h = p.wall_height_m;
  const double x0 = -1.0, x1 = L, y0 = -W / 2, y1 = W / 2;
  GeneratedWorld w;
  w.start = {0, 0, 0};
  w.goal = {L - 1.0, 0, 0};
  std::string body;
  body += box("wall_south", x0 - t, y0 - t / 2, x1 + t, y0 - t / 2, t, h, "wall");
  body += box("wall_north", x0 - t, y1 + t / 2, x1 + t, y1 + t / 2, t, h, "wall");
  body += box("wall_west", x0 - t / 2, y0, x0 - t / 2, y1, t, h, "wall");
  body += box("wall_east", x1 + t / 2, y0, x1 + t / 2, y1, t, h, "wall");
  const int count = static_cast<int>(std::lround(p.clutter_density * (x1 - x0) * W));
  const double smin = std::min(p.clutter_min_size_m, p.clutter_max_size_m), smax = std::max(p.clutter_min_size_m, p.clutter_max_size_m);
  for (int i = 0; i < count; ++i) {
    const double size = rng.uniform(smin, smax);
    const double cx = rng.uniform(x0 + size, x1 - size), cy = rng.uniform(y0 + size, y1 - size);
    const bool is_box = rng.uniform() < 0.5;
    const double yaw = rng.uniform(-3.14159, 3.14159);
    const double reach = is_box ? size * 0.7072 : size / 2;
    if (std::hypot(cx - w.start.x, cy - w.start.y) < p.clutter_keep_clear_m + reach ||
        std::hypot(cx - w.goal.x, cy - w.goal.y) < p.clutter_keep_clear_m + reach) {
      continue;
    }
    if (is_box) {
      body += fmt::format(R"(    <geom name="box_{}" type="box" pos="{} {} {}" size="{} {} {}" euler="0 0 {}" material="obstacle"/>
)",
                          i, num(cx), num(cy), num(h / 2), num(size / 2), num(size / 2), num(h / 2), num(yaw));
    } else {
      body += cylinder(fmt::format("cyl_{}", i), cx, cy, size / 2, h, "obstacle");
    }
  }
  w.mjcf = header("clutter", fmt::format("generated by carbench: clutter:{}, {} x {} m, {} obstacles per m^2", seed, num(L), num(W),
                                         num(p.clutter_density)),
                  std::max(L, W) + 2) +
           body + sites(w.start, w.goal) + kFooter;
  return w;
}

// Every obstacle and path point (the goal included) on the world's floor: a path or a world in
// other units or another frame would otherwise put the goal off the map.
void checkOnFloor(const BarnWorld& w, double half) {
  auto off = [half](double x, double y) { return !(std::abs(x) <= half && std::abs(y) <= half); };
  for (std::size_t i = 0; i < w.path.size(); ++i) {
    if (off(w.path[i].x, w.path[i].y)) {
      const std::string what = i + 1 == w.path.size() ? "the goal" : fmt::format("path point {}", i);
      throw core::ConfigError(fmt::format("{}: {} at ({}, {}) m is outside the map (the world's floor, |x|, |y| <= {} m)",
                                          w.files.path, what, w.path[i].x, w.path[i].y, half));
    }
  }
  for (const auto& c : w.cylinders) {
    if (off(c.x, c.y)) {
      throw core::ConfigError(fmt::format("{}: a cylinder at ({}, {}) m is outside the map (the world's floor, |x|, |y| <= {} m)",
                                          w.files.world, c.x, c.y, half));
    }
  }
}

GeneratedWorld barn(std::uint64_t index, const WorldGenParams& p, const std::string& source) {
  constexpr double kFloorHalf = 20.0;
  BarnWorld b;
  try {
    b = loadBarnWorld(barnDir(p), index);
    checkOnFloor(b, kFloorHalf);
  } catch (const core::ConfigError& e) {
    throw core::ConfigError(fmt::format("{}: world.file = \"barn:{}\": {}", source, index, e.what()));
  }
  GeneratedWorld w;
  w.start = kBarnStart;
  w.goal = kBarnGoal;
  w.reference_length_m = b.reference_length_m;
  std::string body;
  for (std::size_t i = 0; i < b.cylinders.size(); ++i) {
    const auto& c = b.cylinders[i];
    body += cylinderAt(fmt::format("cyl_{}", i), c.x, c.y, c.z, c.radius, c.length, "obstacle");
  }
  w.mjcf = header(fmt::format("barn_{}", index),
                  fmt::format("BARN world {} ({} cylinders) from {}; reference path {:.3f} m", index, b.cylinders.size(),
                              b.files.world, w.reference_length_m),
                  kFloorHalf) +
           body + sites(w.start, w.goal) + kFooter;
  return w;
}

}  // namespace

std::string barnDir(const WorldGenParams& params) {
  if (!params.barn_dir.empty()) return params.barn_dir;
  if (const char* env = std::getenv("CARBENCH_BARN_DIR"); env != nullptr && *env != '\0') return env;
  return (fs::path(dataDir()) / "data" / "barn").string();  // shipped copy (data/barn/README.md)
}

bool isGeneratedWorld(const std::string& name) {
  return name.starts_with("corridor:") || name.starts_with("clutter:") || name.starts_with("barn:");
}

GeneratedWorld generateWorld(const std::string& name, const WorldGenParams& params, const std::string& source) {
  const auto colon = name.find(':');
  const std::string kind = name.substr(0, colon);
  const std::uint64_t n = parseIndex(name, colon == std::string::npos ? "" : name.substr(colon + 1), source);
  if (kind == "corridor") return corridor(n, params);
  if (kind == "clutter") return clutter(n, params);
  if (kind == "barn") return barn(n, params, source);
  throw core::ConfigError(fmt::format("{}: world.file = \"{}\": generated worlds are corridor:SEED, clutter:SEED, barn:N", source, name));
}

std::optional<core::Pose2> worldGoal(const mjModel* m) {
  const int id = mj_name2id(m, mjOBJ_SITE, "goal");
  if (id < 0) return std::nullopt;
  const mjtNum* q = m->site_quat + 4 * id;
  const double yaw = std::atan2(2 * (q[0] * q[3] + q[1] * q[2]), 1 - 2 * (q[2] * q[2] + q[3] * q[3]));
  // The site is in a world-fixed frame (worldbody).
  return core::Pose2{m->site_pos[3 * id], m->site_pos[3 * id + 1], yaw};
}

}  // namespace carbench::sim
