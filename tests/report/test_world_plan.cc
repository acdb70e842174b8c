// Plan-view footprints of the shipped worlds' static geoms.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "report/report_fixture.h"
#include "report/world_plan.h"
#include "sim/world.h"

namespace carbench::report {
namespace {

const Footprint& byName(const std::vector<Footprint>& fps, const std::string& name) {
  auto it = std::find_if(fps.begin(), fps.end(), [&](const Footprint& f) { return f.name == name; });
  if (it == fps.end()) throw std::runtime_error("no footprint " + name);
  return *it;
}

TEST(WorldPlan, TrackHallWallsAndPillars) {
  const auto fps = worldFootprints(sim::resolveWorldFile("track_hall"));
  // 4 walls + 8 pillars; the floor plane is not an obstacle.
  ASSERT_EQ(fps.size(), 12u);
  EXPECT_TRUE(std::none_of(fps.begin(), fps.end(), [](const Footprint& f) { return f.name == "floor"; }));
  const auto& wall = byName(fps, "wall_south");  // pos 3 -5.05, half sizes 6.1 x 0.05
  EXPECT_EQ(wall.type, "box");
  ASSERT_EQ(wall.polygon.size(), 4u);
  double x0 = 1e9, x1 = -1e9, y0 = 1e9, y1 = -1e9;
  for (const auto& p : wall.polygon) {
    x0 = std::min(x0, p.x);
    x1 = std::max(x1, p.x);
    y0 = std::min(y0, p.y);
    y1 = std::max(y1, p.y);
  }
  EXPECT_NEAR(x0, -3.1, 1e-9);
  EXPECT_NEAR(x1, 9.1, 1e-9);
  EXPECT_NEAR(y0, -5.1, 1e-9);
  EXPECT_NEAR(y1, -5.0, 1e-9);
  EXPECT_NEAR(wall.top_z, 0.5, 1e-9);
  const auto& pillar = byName(fps, "pillar_ne");  // cylinder r 0.2 at (8.55, 3.5)
  EXPECT_EQ(pillar.type, "cylinder");
  EXPECT_TRUE(pillar.polygon.empty());
  EXPECT_NEAR(pillar.radius, 0.2, 1e-12);
  EXPECT_NEAR(pillar.centre.x, 8.55, 1e-12);
  EXPECT_NEAR(pillar.centre.y, 3.5, 1e-12);
  EXPECT_EQ(pillar.fill.size(), 7u);  // "#rrggbb" from the material
}

TEST(WorldPlan, RotatedBoxIsARotatedRectangle) {
  const auto fps = worldFootprints(sim::resolveWorldFile("loop_corridor"));
  const auto& c = byName(fps, "chamfer_nw");  // pos -2.45 6.45, half 0.5 x 0.05, yaw 45 deg
  ASSERT_EQ(c.polygon.size(), 4u);
  for (const auto& p : c.polygon) {
    EXPECT_NEAR(std::hypot(p.x + 2.45, p.y - 6.45), std::hypot(0.5, 0.05), 1e-6);
  }
  // A corner lies along the 45-degree diagonal, further out than an axis-aligned box's would.
  double xmax = -1e9;
  for (const auto& p : c.polygon) xmax = std::max(xmax, p.x);
  EXPECT_NEAR(xmax, -2.45 + (0.5 + 0.05) * std::sqrt(0.5), 1e-6);
}

TEST(WorldPlan, HeightFieldsAndPlanesAreSkippedAndBadFilesAreConfigErrors) {
  const auto fps = worldFootprints(sim::resolveWorldFile("rough"));
  EXPECT_EQ(fps.size(), 4u) << "four walls; the cobblestone hfield and the floor plane are not obstacles";
  EXPECT_TRUE(worldFootprints(sim::resolveWorldFile("flat")).empty());
  const auto bad = testing::freshDir("badworld") / "bad.xml";
  testing::writeFile(bad, "<mujoco><worldbody><geom type=\"box\"/></worldbody");
  EXPECT_THROW(worldFootprints(bad.string()), core::ConfigError);
}

TEST(WorldPlan, ShapesCarryTheColourAndATooltip) {
  const auto shapes = footprintShapes(worldFootprints(sim::resolveWorldFile("track_hall")));
  ASSERT_EQ(shapes.size(), 12u);
  for (const auto& s : shapes) {
    EXPECT_FALSE(s.tooltip.empty());
    EXPECT_EQ(s.fill.front(), '#');
    EXPECT_NE(s.fill, s.stroke) << "the outline is darker than the fill";
  }
}

}  // namespace
}  // namespace carbench::report
