// Generated worlds (corridor, clutter), BARN worlds from CSV, and the Jackal preset.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <fstream>

#include "core/angles.h"
#include "core/error.h"
#include "fixture.h"
#include "sim/car_presets.h"
#include "sim/world_gen.h"
#include "sim/world_map.h"
#include "support/config_error.h"
#include "support/test_data.h"

namespace carbench::sim {
namespace {

namespace fs = std::filesystem;
using testing::MujocoTest;

class WorldGenTest : public MujocoTest {};

std::string tempFile(const std::string& name, const std::string& text) {
  const fs::path p = fs::temp_directory_path() / ("carbench_test_" + name);
  std::ofstream(p) << text;
  return p.string();
}

using test_support::errorOf;

int countGeoms(const mjModel* m, const std::string& prefix) {
  int n = 0;
  for (int g = 0; g < m->ngeom; ++g) {
    const char* name = mj_id2name(m, mjOBJ_GEOM, g);
    n += name != nullptr && std::string(name).starts_with(prefix) ? 1 : 0;
  }
  return n;
}

TEST_F(WorldGenTest, BarnCsvLoadsEveryCylinderAndComposes) {
  const std::string dir = barnDir({});
  REQUIRE_DATA((fs::path(dir) / "world_0.csv").string());  // shipped in data/barn
  for (int index : {0, 123, 199}) {
    SCOPED_TRACE(index);
    const std::string file = (fs::path(dir) / ("world_" + std::to_string(index) + ".csv")).string();
    std::ifstream in(file);
    int lines = 0;
    for (std::string l; std::getline(in, l);) lines += l.empty() ? 0 : 1;
    const auto cylinders = readBarnWorldCsv(file);
    EXPECT_EQ(static_cast<int>(cylinders.size()), lines - 1);
    for (const auto& c : cylinders) EXPECT_DOUBLE_EQ(c.radius, 0.075);
    SimParams p = testing::quietParams("barn:" + std::to_string(index));
    Simulator s(p, 1);
    EXPECT_EQ(countGeoms(s.model(), "cyl_"), lines - 1);
    const auto goal = worldGoal(s.model());
    ASSERT_TRUE(goal.has_value());
    EXPECT_NEAR(goal->x, -2.25, 1e-9);
    EXPECT_NEAR(goal->y, 13.0, 1e-9);
    const auto w = generateWorld("barn:" + std::to_string(index), {}, "test");
    EXPECT_GT(w.reference_length_m, 10.0);  // start to goal is 10 m in a straight line
    EXPECT_LT(w.reference_length_m, 20.0);
  }
}

TEST_F(WorldGenTest, BadBarnFilesAreClearErrors) {
  EXPECT_NE(errorOf([] { readBarnWorldCsv(tempFile("empty.csv", "")); }).find("empty file"), std::string::npos);
  EXPECT_NE(errorOf([] { readBarnWorldCsv(tempFile("header.csv", "x,y,radius\n")); }).find("no cylinders"), std::string::npos);
  const std::string bad = errorOf([] { readBarnWorldCsv(tempFile("bad.csv", "x,y,radius\n1,2,0.075\n1,zwei,0.075\n")); });
  EXPECT_NE(bad.find("line 3"), std::string::npos) << bad;
  EXPECT_NE(bad.find("bad.csv"), std::string::npos) << bad;
  EXPECT_NE(errorOf([] { readBarnWorldCsv(tempFile("cols.csv", "x,y,radius\n1,2\n")); }).find("expected 3 values"), std::string::npos);
  EXPECT_NE(errorOf([] { readBarnWorldCsv(tempFile("hdr.csv", "a,b,c\n1,2,3\n")); }).find("header"), std::string::npos);
  EXPECT_NE(errorOf([] { readBarnPathCsv(tempFile("path.csv", "x,y\n1,2\n")); }).find("at least two"), std::string::npos);
  EXPECT_NE(errorOf([] { readBarnWorldCsv("/nonexistent/world_0.csv"); }).find("cannot open"), std::string::npos);
  WorldGenParams p;
  p.barn_dir = "/nonexistent";
  EXPECT_NE(errorOf([&] { generateWorld("barn:3", p, "s.json"); }).find("/nonexistent is not a folder"), std::string::npos);
  EXPECT_NE(errorOf([] { generateWorld("barn:x", {}, "s.json"); }).find("integer"), std::string::npos);
  EXPECT_NE(errorOf([] { generateWorld("maze:1", {}, "s.json"); }).find("corridor:SEED"), std::string::npos);
}

TEST_F(WorldGenTest, CorridorIsDeterministicAndAsWideAsAsked) {
  WorldGenParams p;
  EXPECT_EQ(generateWorld("corridor:5", p, "t").mjcf, generateWorld("corridor:5", p, "t").mjcf);
  EXPECT_NE(generateWorld("corridor:5", p, "t").mjcf, generateWorld("corridor:6", p, "t").mjcf);
  SimParams sp = testing::quietParams("corridor:5");
  Simulator s(sp, 1);
  const auto goal = worldGoal(s.model());
  ASSERT_TRUE(goal.has_value());
  // The free width across the first narrow segment (x = 2.5, heading +x): count free cells.
  const core::OccupancyGrid g = worldOccupancyGrid(s.model(), {.resolution_m = 0.01});
  int cx, cy;
  g.worldToCell(2.5, 0.0, &cx, &cy);
  ASSERT_FALSE(g.occupied(cx, cy));
  int hi = cy, lo = cy;
  while (!g.occupied(cx, hi + 1)) ++hi;
  while (!g.occupied(cx, lo - 1)) --lo;
  const double width = (hi - lo + 1) * 0.01;
  EXPECT_NEAR(width, p.corridor_width_m, 0.03);
  testing::driveFor(s, 0.2, 0.0, 0.3);
  expectNoDataWarnings(s);
}

TEST_F(WorldGenTest, ClutterKeepsStartAndGoalClear) {
  SimParams sp = testing::quietParams("clutter:3");
  Simulator s(sp, 1);
  const core::OccupancyGrid g = worldOccupancyGrid(s.model(), {});
  const auto goal = worldGoal(s.model());
  ASSERT_TRUE(goal.has_value());
  for (const core::Pose2& p : {core::Pose2{0, 0, 0}, *goal}) {
    for (double dx = -0.8; dx <= 0.8; dx += 0.05) {
      for (double dy = -0.8; dy <= 0.8; dy += 0.05) {
        if (std::hypot(dx, dy) > 0.8) continue;
        int cx, cy;
        g.worldToCell(p.x + dx, p.y + dy, &cx, &cy);
        EXPECT_FALSE(g.occupied(cx, cy)) << p.x + dx << ", " << p.y + dy;
      }
    }
  }
  EXPECT_GT(countGeoms(s.model(), "box_") + countGeoms(s.model(), "cyl_"), 5);
}

TEST_F(WorldGenTest, JackalPresetHasTheBenchmarkFootprintAndLidar) {
  core::Json j = {{"car", {{"preset", "jackal"}, {"motor", {{"tau_s", 0.1}}}}}, {"world", {{"file", "flat"}}}};
  const SimParams p = readSimParams(&j, "test");
  EXPECT_DOUBLE_EQ(p.car.geometry.chassis_length_m, 0.42);
  EXPECT_DOUBLE_EQ(p.car.geometry.chassis_width_m, 0.31);
  EXPECT_DOUBLE_EQ(p.car.motor.max_wheel_speed_mps, 2.0);
  EXPECT_DOUBLE_EQ(p.car.motor.tau_s, 0.1);  // the file's own key wins
  EXPECT_EQ(p.lidar.beams, 720);
  EXPECT_NEAR(p.lidar.fov_rad, 1.5 * core::kPi, 1e-9);
  EXPECT_DOUBLE_EQ(p.lidar.range_max_m, 30.0);
  // The wheels make the 0.416 m width (tests/sim/test_skid_steer.cc checks the whole footprint).
  EXPECT_NEAR(p.car.trueTrack() + p.car.geometry.wheel_width_m, 0.416, 0.001);
  Simulator s(p, 1);
  testing::driveFor(s, 1.5, 0.0, 2.0);
  EXPECT_NEAR(s.truth().linear_velocity.x(), 1.5, 0.15);
  expectNoDataWarnings(s);
  core::Json bad = {{"car", {{"preset", "tank"}}}};
  EXPECT_NE(errorOf([&] { readSimParams(&bad, "b.json"); }).find("car.preset"), std::string::npos);
}

}  // namespace
}  // namespace carbench::sim
