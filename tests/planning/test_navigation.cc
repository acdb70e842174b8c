// Costmap, A*, DWA and the navigator on hand-made grids and scans: no simulator.
#include <gtest/gtest.h>

#include "support/config_error.h"

#include <algorithm>
#include <cmath>

#include "core/angles.h"
#include "core/params.h"
#include "planning/costmap.h"
#include "planning/dwa.h"
#include "planning/global_planner.h"
#include "planning/navigator.h"

namespace carbench::planning {
namespace {

using core::OccupancyGrid;
using core::Pose2;

// A free w x h grid of `res` cells with its origin at (0, 0).
OccupancyGrid freeGrid(int w, int h, double res) { return OccupancyGrid(w, h, res, {0, 0, 0}, OccupancyGrid::kFree); }

void fillRect(OccupancyGrid& g, int x0, int y0, int x1, int y1) {
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) g.at(x, y) = OccupancyGrid::kOccupied;
}

TEST(Costmap, DistanceTransformIsExact) {
  OccupancyGrid g = freeGrid(20, 10, 0.1);
  g.at(5, 5) = OccupancyGrid::kOccupied;
  Costmap cm(g, 0.2, CostmapParams{});
  EXPECT_DOUBLE_EQ(cm.distance(5, 5), 0.0);
  EXPECT_NEAR(cm.distance(8, 9), 0.5, 1e-6);  // 3-4-5 triangle
  EXPECT_NEAR(cm.distance(15, 5), 1.0, 1e-6);
  EXPECT_EQ(cm.cost(5, 5), Costmap::kLethal);
  EXPECT_EQ(cm.cost(6, 5), Costmap::kInscribed);
  EXPECT_LT(cm.cost(9, 5), Costmap::kInscribed);
  EXPECT_GT(cm.cost(9, 5), 0);
  EXPECT_EQ(cm.cost(19, 0), 0);
}

TEST(Costmap, ScanMarksAndReplacesTheObstacleLayer) {
  Costmap cm(freeGrid(40, 40, 0.1), 0.1, CostmapParams{});
  core::LaserScan scan;
  scan.angle_min = 0;
  scan.angle_increment = 0.1;
  scan.range_min = 0.1;
  scan.range_max = 10;
  scan.ranges = {1.0f, std::numeric_limits<float>::infinity()};
  cm.updateScan(scan, {2.0, 2.0, 0.0});
  EXPECT_TRUE(cm.obstacle(30, 20));
  scan.ranges = {1.5f, 1.5f};
  cm.updateScan(scan, {2.0, 2.0, 0.0});
  EXPECT_FALSE(cm.obstacle(30, 20));
  EXPECT_TRUE(cm.obstacle(35, 20));
}

TEST(GlobalPlanner, FindsTheKnownShortestPathOnASmallGrid) {
  // 10 x 10 cells of 1 m, a wall at x = 5 from y = 0 to 7: the shortest 8-connected path from
  // (1, 1) to (8, 1) goes over the wall's end at y = 8.
  OccupancyGrid g = freeGrid(10, 10, 1.0);
  fillRect(g, 5, 0, 5, 7);
  Costmap cm(g, 0.1, CostmapParams{.inflation_radius_m = 0.0});
  GlobalPlannerParams p;
  p.cost_weight = 0;
  p.smooth = false;
  p.refine_iterations = 0;
  GlobalPlanner planner(p);
  const PlanResult r = planner.plan(cm, {1.5, 1.5, 0}, {8.5, 1.5, 0});
  ASSERT_TRUE(r.ok()) << planStatusName(r.status);
  // From (1,1) up to (4,7) diagonally 3 + straight 3, over (5,8) by two diagonals, down to
  // (8,1) : octile distance from (1,1) to (5,8) = 4 diag + 3 straight, (5,8) to (8,1) = 3 diag
  // + 4 straight: 7 diagonals + 7 straights.
  double len = 0;
  for (std::size_t i = 1; i < r.cells.size(); ++i) {
    len += std::hypot(r.cells[i].first - r.cells[i - 1].first, r.cells[i].second - r.cells[i - 1].second);
  }
  EXPECT_NEAR(len, 7 + 7 * std::sqrt(2.0), 1e-9);
  bool crosses_top = false;
  for (const auto& c : r.cells) {
    EXPECT_FALSE(g.occupied(c.first, c.second));
    crosses_top = crosses_top || (c.first == 5 && c.second == 8);
  }
  EXPECT_TRUE(crosses_top);
  EXPECT_NEAR(polylineLength(r.path), len, 1e-6);
}

TEST(GlobalPlanner, SmoothingShortensWithoutTouchingObstacles) {
  OccupancyGrid g = freeGrid(60, 60, 0.1);
  fillRect(g, 30, 0, 32, 40);
  Costmap cm(g, 0.15, CostmapParams{});
  GlobalPlanner raw({.smooth = false}), smooth({});
  const auto a = raw.plan(cm, {1, 1, 0}, {5, 1, 0});
  const auto b = smooth.plan(cm, {1, 1, 0}, {5, 1, 0});
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_LT(polylineLength(b.path), polylineLength(a.path));
  for (const auto& p : b.path.points) EXPECT_GE(cm.distanceAt(p.x, p.y), 0.15 - 1e-9);
}

TEST(GlobalPlanner, ReportsNoPathWhenBlocked) {
  OccupancyGrid g = freeGrid(20, 20, 0.1);
  fillRect(g, 10, 0, 10, 19);  // a wall across the whole map
  Costmap cm(g, 0.05, CostmapParams{});
  GlobalPlanner planner({});
  EXPECT_EQ(planner.plan(cm, {0.5, 1, 0}, {1.5, 1, 0}).status, PlanStatus::kNoPath);
  EXPECT_EQ(planner.plan(cm, {0.5, 1, 0}, {1.05, 1, 0}).status, PlanStatus::kGoalInObstacle);
  EXPECT_EQ(planner.plan(cm, {0.5, 1, 0}, {5, 1, 0}).status, PlanStatus::kGoalOutsideMap);
  EXPECT_EQ(planner.plan(cm, {-3, 1, 0}, {0.5, 0.5, 0}).status, PlanStatus::kStartOutsideMap);
}

TEST(GlobalPlanner, FootprintWiderThanEveryGapHasNoPath) {
  // A wall with a 0.3 m gap: a robot of inscribed radius 0.1 passes, one of 0.2 does not.
  OccupancyGrid g = freeGrid(40, 40, 0.05);
  fillRect(g, 20, 0, 20, 14);
  fillRect(g, 20, 21, 20, 39);
  GlobalPlanner planner({});
  EXPECT_TRUE(planner.plan(Costmap(g, 0.1, {}), {0.3, 0.3, 0}, {1.7, 0.3, 0}).ok());
  EXPECT_EQ(planner.plan(Costmap(g, 0.2, {}), {0.3, 0.3, 0}, {1.7, 0.3, 0}).status, PlanStatus::kNoPath);
}

// A straight global path along +x from (x0, y) to (x1, y).
TEST(Costmap, ScanMemoryKeepsHitsUntilABeamPassesThrough) {
  CostmapParams p;
  p.scan_memory = true;
  OccupancyGrid g = freeGrid(40, 40, 0.1);
  g.at(5, 35) = OccupancyGrid::kOccupied;  // a static cell on the last beam's way
  Costmap cm(g, 0.1, p);
  // Two hits seen from (0.5, 2.05).
  cm.updateRays({{0.5, 2.05, 3.05, 2.05, true}, {0.5, 2.05, 0.55, 3.05, true}});
  EXPECT_TRUE(cm.obstacle(30, 20));
  EXPECT_TRUE(cm.obstacle(5, 30));
  // A later scan that does not reach (3.05, 2.05) keeps it; one hit outlasts two beams through
  // it, the third clears it.
  cm.updateRays({{0.5, 2.05, 0.55, 3.05, true}});
  EXPECT_TRUE(cm.obstacle(30, 20));
  for (int k = 0; k < 3; ++k) {
    EXPECT_TRUE(cm.obstacle(30, 20)) << k;
    cm.updateRays({{0.5, 2.05, 3.65, 2.05, false}});
  }
  EXPECT_FALSE(cm.obstacle(30, 20));
  EXPECT_FALSE(cm.obstacle(36, 20));  // no hit: nothing marked at the end
  EXPECT_TRUE(cm.obstacle(5, 30));
  // Static cells stay, whatever passes through them; (5, 30) was hit twice (evidence 6).
  for (int k = 0; k < 6; ++k) cm.updateRays({{0.55, 0.5, 0.55, 3.95, false}});
  EXPECT_TRUE(cm.obstacle(5, 35));
  EXPECT_FALSE(cm.obstacle(5, 30));
  EXPECT_LT(cm.distance(6, 35), 0.1 + 1e-6);
  // Without memory, updateRays is updatePoints of the hits: the next scan replaces the last.
  Costmap plain(g, 0.1, {});
  plain.updateRays({{0.5, 2.05, 3.05, 2.05, true}});
  plain.updateRays({{0.5, 2.05, 0.55, 3.05, true}});
  EXPECT_FALSE(plain.obstacle(30, 20));
  EXPECT_TRUE(plain.obstacle(5, 30));
}

core::Path straight(double x0, double x1, double y) {
  core::Path p;
  for (double x = x0; x <= x1 + 1e-9; x += 0.05) p.points.push_back({x, y, 0, 0, 0, 0, 0});
  fillPathGeometry(p);
  return p;
}

DwaParams testDwa() {
  DwaParams p;
  p.max_v_mps = 0.5;
  p.acc_v_mps2 = 1.0;
  return p;
}

FootprintParams boxRobot() {
  FootprintParams f;
  f.length_m = 0.3;
  f.width_m = 0.2;
  f.safety_margin_m = 0.02;
  return f;
}

TEST(Dwa, AvoidsAWallStraightAhead) {
  // A wall segment 1 m ahead across the path, open above it: the planner turns.
  OccupancyGrid g = freeGrid(100, 100, 0.05);
  fillRect(g, 40, 30, 41, 50);  // x = 2.0 .. 2.1, y = 1.5 .. 2.55
  Costmap cm(g, boxRobot().inscribedRadius(), {});
  GlobalPlanner gp({});
  const auto plan = gp.plan(cm, {1.0, 2.0, 0}, {4.0, 2.0, 0});
  ASSERT_TRUE(plan.ok());
  DwaPlanner dwa(testDwa(), boxRobot());
  // Drive the DWA in closed loop with perfect kinematics.
  Pose2 pose{1.0, 2.0, 0};
  double v = 0.0, w = 0.0;
  std::size_t hint = 0;
  double min_clear = 1e9;
  for (int k = 0; k < 300 && std::hypot(pose.x - 4.0, pose.y - 2.0) > 0.2; ++k) {
    const DwaResult r = dwa.compute(cm, plan.path, &hint, pose, v, w, v, w, 10.0);
    ASSERT_TRUE(r.ok) << "step " << k;
    v = r.v;
    w = r.omega;
    pose.x += v * std::cos(pose.yaw) * 0.05;
    pose.y += v * std::sin(pose.yaw) * 0.05;
    pose.yaw += w * 0.05;
    FootprintParams bare = boxRobot();
    bare.safety_margin_m = 0;
    min_clear = std::min(min_clear, footprintClearance(cm, bare, pose, 1.0));
  }
  EXPECT_LT(std::hypot(pose.x - 4.0, pose.y - 2.0), 0.2);
  EXPECT_GT(min_clear, 0.0);
}

TEST(Dwa, StopsForAnObstacleItCannotPass) {
  // A corridor closed by a wall: no admissible sample moves into it; the car stops in front.
  OccupancyGrid g = freeGrid(100, 40, 0.05);
  fillRect(g, 0, 10, 99, 10);
  fillRect(g, 0, 30, 99, 30);
  fillRect(g, 50, 10, 51, 30);  // the wall at x = 2.5
  Costmap cm(g, boxRobot().inscribedRadius(), {});
  const core::Path path = straight(0.5, 4.5, 1.0);  // straight through the wall
  DwaPlanner dwa(testDwa(), boxRobot());
  Pose2 pose{0.5, 1.0, 0};
  double v = 0.5, w = 0.0;
  std::size_t hint = 0;
  for (int k = 0; k < 200; ++k) {
    const DwaResult r = dwa.compute(cm, path, &hint, pose, v, w, v, w, 10.0);
    v = r.ok ? r.v : 0.0;
    w = r.ok ? r.omega : 0.0;
    pose.x += v * std::cos(pose.yaw) * 0.05;
    pose.y += v * std::sin(pose.yaw) * 0.05;
    pose.yaw += w * 0.05;
  }
  FootprintParams bare = boxRobot();
  bare.safety_margin_m = 0;
  EXPECT_GT(footprintClearance(cm, bare, pose, 1.0), 0.0);
  EXPECT_LT(pose.x, 2.5 - 0.15);
  EXPECT_NEAR(v, 0.0, 0.05);
}

TEST(Dwa, NeverSelectsACollidingSample) {
  // Clutter around the robot; every sample's rollout is checked independently.
  OccupancyGrid g = freeGrid(80, 80, 0.05);
  for (int i = 0; i < 12; ++i) fillRect(g, 30 + (i * 7) % 20, 25 + (i * 11) % 30, 31 + (i * 7) % 20, 26 + (i * 11) % 30);
  Costmap cm(g, boxRobot().inscribedRadius(), {});
  DwaPlanner dwa(testDwa(), boxRobot());
  const core::Path path = straight(1.0, 3.8, 2.0);
  FootprintParams bare = boxRobot();
  bare.safety_margin_m = 0;
  int tracking_chosen = 0;
  for (double yaw : {-0.6, 0.0, 0.4, 1.2}) {
    std::vector<DwaSample> samples;
    std::size_t hint = 0;
    const Pose2 start{1.0, 2.0, yaw};
    const DwaResult r = dwa.compute(cm, path, &hint, start, 0.3, 0.0, 0.3, 0.0, 10.0, &samples);
    // 16 x 8 arcs of the fan, then one path-tracking rollout per speed.
    ASSERT_EQ(samples.size(), 128u + 16u);
    for (std::size_t i = 0; i < samples.size(); ++i) {
      const auto& s = samples[i];
      EXPECT_EQ(s.tracking, i >= 128u);
      double clear;
      Pose2 end;
      DwaRolloutOptions o;
      o.margin = r.margin_m;
      double first_w = 0;
      if (s.tracking) {
        o.track = &path;
        o.first_w = &first_w;
      }
      EXPECT_EQ(dwa.rollout(cm, start, 0.3, 0.0, s.v, s.omega, &clear, &end, o), s.admissible);
      if (s.tracking) {
        EXPECT_DOUBLE_EQ(first_w, s.omega);
      }
    }
    EXPECT_NEAR(r.margin_m, boxRobot().safety_margin_m, 1e-9);  // the start is clear of the margin
    if (!r.ok) continue;
    EXPECT_TRUE(r.best.admissible);
    if (r.best.tracking) {
      // Re-simulate the tracking rollout finely without margin: it never touches an obstacle.
      ++tracking_chosen;
      DwaParams fine = testDwa();
      fine.sim_dt_s = 0.01;
      double clear;
      Pose2 end;
      DwaRolloutOptions o;
      o.track = &path;
      o.margin = 0.0;
      EXPECT_TRUE(DwaPlanner(fine, bare).rollout(cm, start, 0.3, 0.0, r.v, 0.0, &clear, &end, o));
      continue;
    }
    // Re-simulate the chosen arc finely and check the footprint at every step.
    double x = 1.0, y = 2.0, th = yaw, vc = 0.3, wc = 0.0;
    for (int k = 0; k < 150; ++k) {
      const double dt = 0.01;
      vc = vc < r.v ? std::min(r.v, vc + 1.0 * dt) : std::max(r.v, vc - 1.0 * dt);
      wc = wc < r.omega ? std::min(r.omega, wc + 4.0 * dt) : std::max(r.omega, wc - 4.0 * dt);
      x += vc * std::cos(th) * dt;
      y += vc * std::sin(th) * dt;
      th += wc * dt;
      EXPECT_GT(footprintClearance(cm, bare, {x, y, th}, 0.5), 0.0);
    }
  }
  // At yaw 1.2 (facing away from the path) the tracking rollout steering back wins.
  EXPECT_GE(tracking_chosen, 1);
}

TEST(GlobalPlanner, RefinementCentresThePathInANarrowPassage) {
  // Open room, then a 0.6 m passage (y = 1.0 .. 1.6) with its walls 4 m long; the start and the
  // goal sit off the passage's centre line y = 1.3, so shortcuts run along one wall.
  OccupancyGrid room = freeGrid(160, 100, 0.025);
  fillRect(room, 60, 0, 119, 39);    // below the passage: y < 1.0
  fillRect(room, 60, 64, 119, 99);   // above the passage: y >= 1.6
  Costmap cm(room, 0.2, CostmapParams{.inflation_radius_m = 0.5});
  GlobalPlannerParams raw_params;
  raw_params.refine_iterations = 0;
  GlobalPlanner raw(raw_params), refined({});
  const Pose2 start{0.5, 1.05, 0}, goal{3.5, 1.55, 0};
  const PlanResult a = raw.plan(cm, start, goal), b = refined.plan(cm, start, goal);
  ASSERT_TRUE(a.ok() && b.ok());
  double worst_raw = 0, worst_refined = 0;
  for (const auto& p : a.path.points)
    if (p.x > 1.7 && p.x < 2.8) worst_raw = std::max(worst_raw, std::abs(p.y - 1.3));
  for (const auto& p : b.path.points) {
    if (p.x > 1.7 && p.x < 2.8) worst_refined = std::max(worst_refined, std::abs(p.y - 1.3));
    EXPECT_GE(cm.distanceAt(p.x, p.y), 0.2 - 1e-9);
  }
  EXPECT_LT(worst_refined, 0.02);  // within a cell of the centre line deep in the passage
  EXPECT_GT(worst_raw, worst_refined);
  EXPECT_NEAR(b.path.points.front().x, start.x, 1e-9);
  EXPECT_NEAR(b.path.points.back().y, goal.y, 1e-9);
}

TEST(Dwa, FanCentresOnTheCommandAndRectangleSpansTheWindow) {
  DwaParams p = testDwa();
  DwaPlanner fan(p, boxRobot());
  std::vector<std::pair<double, double>> s;
  fan.sampleVelocities(0.3, 0.15, 0.0, 10.0, &s);
  ASSERT_EQ(s.size(), 128u);
  double vmin = 1e9, vmax = -1e9;
  for (auto [v, w] : s) vmin = std::min(vmin, v), vmax = std::max(vmax, v);
  EXPECT_NEAR(vmin, 0.15, 1e-9);
  EXPECT_NEAR(vmax, 0.45, 1e-9);
  // Every speed has the current command's curvature (0.5 1/m) as a sample, and the
  // curvatures spread by fan_kappa_min (or less, capped by fan_lateral_spread_m) about it.
  auto spread = [&](double path_kappa) {
    fan.sampleVelocities(0.3, 0.15, path_kappa, 10.0, &s);
    double widest = 0;
    for (std::size_t i = 0; i < s.size(); i += 8) {
      bool centre = false;
      for (std::size_t k = i; k < i + 8; ++k) {
        centre = centre || std::abs(s[k].second - 0.5 * s[k].first) < 1e-12;
        widest = std::max(widest, std::abs(s[k].second / s[k].first - 0.5));
      }
      EXPECT_TRUE(centre) << "v = " << s[i].first;
    }
    return widest;
  };
  const double straight = spread(0.0), curving = spread(1.0);
  EXPECT_LE(straight, p.fan_kappa_min + 1e-9);
  EXPECT_GT(curving, straight);  // a curving path widens the fan
  p.sampling = DwaSampling::kRectangle;
  DwaPlanner rect(p, boxRobot());
  rect.sampleVelocities(0.3, 0.2, 0.0, 10.0, &s);
  vmin = 1e9, vmax = -1e9;
  double wmin = 1e9, wmax = -1e9;
  for (auto [v, w] : s) {
    vmin = std::min(vmin, v), vmax = std::max(vmax, v), wmin = std::min(wmin, w), wmax = std::max(wmax, w);
  }
  EXPECT_NEAR(vmin, 0.05, 1e-9);
  EXPECT_NEAR(vmax, 0.5, 1e-9);
  EXPECT_NEAR(wmin, 0.2 - p.acc_omega_radps2 * p.window_s, 1e-9);
  EXPECT_NEAR(wmax, 0.2 + p.acc_omega_radps2 * p.window_s, 1e-9);
}

// The navigator in closed loop with perfect kinematics on a hand-made map.
// One 50 ms control cycle with ideal kinematics: the navigator sees the true state and its
// command is applied at once.
void stepNavigator(Navigator& nav, double t, Pose2* pose, double* v, double* w) {
  core::Odometry odom;
  odom.pose = *pose;
  odom.linear_x = *v;
  odom.angular_z = *w;
  const core::Twist c = nav.compute(t, odom, *v, *w);
  *v = c.linear_x;
  *w = c.angular_z;
  pose->x += *v * std::cos(pose->yaw) * 0.05;
  pose->y += *v * std::sin(pose->yaw) * 0.05;
  pose->yaw = core::wrapAngle(pose->yaw + *w * 0.05);
}

NavigatorParams testNavigator() {
  NavigatorParams p;
  p.footprint = boxRobot();
  p.dwa = testDwa();
  p.costmap.use_scan = false;
  return p;
}

NavOutcome driveNavigator(const OccupancyGrid& map, Pose2 start, Pose2 goal, double time_limit, double* t_end,
                          const NavigatorParams& p = testNavigator()) {
  Navigator nav(p, map, start, goal, {});
  Pose2 pose = start;
  double v = 0, w = 0, t = 0;
  for (; t < time_limit && nav.outcome() == NavOutcome::kNone; t += 0.05) {
    stepNavigator(nav, t, &pose, &v, &w);
  }
  *t_end = t;
  return nav.outcome() == NavOutcome::kNone ? NavOutcome::kTimeout : nav.outcome();
}

TEST(Navigator, OutcomeCodesForReachableUnreachableAndTimeout) {
  OccupancyGrid room = freeGrid(80, 60, 0.05);
  fillRect(room, 0, 0, 79, 0);
  fillRect(room, 0, 59, 79, 59);
  fillRect(room, 0, 0, 0, 59);
  fillRect(room, 79, 0, 79, 59);
  fillRect(room, 40, 0, 41, 40);  // a wall with a way round at the top
  double t = 0;
  EXPECT_EQ(driveNavigator(room, {0.5, 0.5, 0}, {3.5, 0.5, 0}, 60, &t), NavOutcome::kSuccess);
  EXPECT_LT(t, 30);
  EXPECT_EQ(driveNavigator(room, {0.5, 0.5, 0}, {3.5, 0.5, 0}, 2.0, &t), NavOutcome::kTimeout);
  OccupancyGrid closed = room;
  fillRect(closed, 40, 41, 41, 59);
  EXPECT_EQ(driveNavigator(closed, {0.5, 0.5, 0}, {3.5, 0.5, 0}, 60, &t), NavOutcome::kNoPath);
  EXPECT_LT(t, 0.1);
  // A goal inside an obstacle or outside the (grown) map: no path, at once.
  EXPECT_EQ(driveNavigator(room, {0.5, 0.5, 0}, {2.02, 0.5, 0}, 60, &t), NavOutcome::kNoPath);
  EXPECT_EQ(driveNavigator(room, {0.5, 0.5, 0}, {30.0, 0.5, 0}, 60, &t), NavOutcome::kNoPath);  // beyond the outer wall
}

// A corridor 1.5 x the robot's width with 0.35 rad bends, as the generated narrow corridors
// (the Jackal's 0.508 x 0.43 m in 0.645 m, scenarios/nav_corridor.json's DWA limits), driven
// with ideal kinematics: the navigator gets through in good time.
TEST(Navigator, NarrowBendingCorridor) {
  const double res = 0.025, half = 0.3225;
  OccupancyGrid g = freeGrid(440, 160, res);
  const double y1 = 1.0 + 2.5 * std::tan(0.35);
  const std::vector<std::pair<double, double>> centre{{0.3, 1.0}, {3.0, 1.0}, {5.5, y1}, {10.5, y1}};
  for (int cy = 0; cy < g.height; ++cy) {
    for (int cx = 0; cx < g.width; ++cx) {
      double x, y;
      g.cellToWorld(cx, cy, &x, &y);
      double d = 1e9;
      for (std::size_t i = 0; i + 1 < centre.size(); ++i) {
        const double ax = centre[i].first, ay = centre[i].second, bx = centre[i + 1].first, by = centre[i + 1].second;
        const double u = std::clamp(((x - ax) * (bx - ax) + (y - ay) * (by - ay)) / ((bx - ax) * (bx - ax) + (by - ay) * (by - ay)), 0.0, 1.0);
        d = std::min(d, std::hypot(x - ax - u * (bx - ax), y - ay - u * (by - ay)));
      }
      if ((d > half && d < half + 0.1) || (x < 0.3 && d < half + 0.1)) g.at(cx, cy) = OccupancyGrid::kOccupied;
    }
  }
  NavigatorParams p = testNavigator();
  p.footprint.length_m = 0.508;
  p.footprint.width_m = 0.43;
  p.costmap.resolution_m = res;
  p.dwa.max_v_mps = 1.0;
  p.dwa.max_omega_radps = 2.0;
  p.dwa.acc_v_mps2 = 1.5;
  p.dwa.acc_omega_radps2 = 4.0;
  p.dwa.fan_kappa_min = 1.0;
  p.dwa.fan_lateral_spread_m = 1.0;
  const Pose2 start{0.6, 1.0, 0}, goal{9.5, y1, 0};
  double t = 0;
  EXPECT_EQ(driveNavigator(g, start, goal, 60, &t, p), NavOutcome::kSuccess);
  EXPECT_LT(t, 9.0 / 0.5);  // better than 0.5 m/s on average
}

// The progress checker runs the recovery (clear the scan obstacles around the robot, spin a
// full turn, replan) max_recoveries times, then the navigator gives up: stuck.
TEST(Navigator, ProgressCheckerRecoversThenDeclaresStuck) {
  // A goal the planner can reach on the map, but a scan shows a wall the car cannot pass.
  OccupancyGrid g = freeGrid(100, 40, 0.05);
  fillRect(g, 0, 10, 99, 10);
  fillRect(g, 0, 30, 99, 30);
  NavigatorParams p;
  p.footprint = boxRobot();
  p.dwa = testDwa();
  p.progress_checker.time_allowance_s = 3.0;
  p.progress_checker.max_recoveries = 2;
  p.no_path_timeout_s = 1000;
  Navigator nav(p, g, {0.5, 1.0, 0}, {4.5, 1.0, 0}, {});
  Pose2 pose{0.5, 1.0, 0};
  double v = 0, w = 0, spun = 0, t_stuck = 0;
  for (double t = 0; t < 60 && nav.outcome() == NavOutcome::kNone; t += 0.05) {
    if (nav.debug().mode == "spin") spun += std::abs(w) * 0.05;
    t_stuck = t;
    core::LaserScan pts;
    pts.stamp = t;
    pts.range_min = 0.05;
    pts.range_max = 10;
    // Encode the wall as beams from the robot's pose.
    pts.angle_min = -1.2;
    pts.angle_increment = 0.01;
    for (int i = 0; i < 240; ++i) {
      const double a = pose.yaw + pts.angle_min + i * pts.angle_increment;
      const double dx = std::cos(a);
      const double r = dx > 1e-3 ? (2.5 - pose.x) / dx : 1e9;
      const double hy = pose.y + r * std::sin(a);
      pts.ranges.push_back(r > 0 && hy > 0.5 && hy < 1.5 ? static_cast<float>(r) : std::numeric_limits<float>::infinity());
    }
    nav.onScan(pts);
    stepNavigator(nav, t, &pose, &v, &w);
  }
  EXPECT_EQ(nav.outcome(), NavOutcome::kStuck) << navOutcomeName(nav.outcome()) << ": " << nav.reason();
  EXPECT_NE(nav.reason().find("after 2 recoveries"), std::string::npos) << nav.reason();
  // At least two in a row (more if the robot got nearer the goal in between), each with a spin.
  EXPECT_GE(nav.debug().progress_recoveries, 2);
  EXPECT_GT(spun, 2 * 2 * core::kPi - 0.2);
  // Three progress windows of 3 s, two spins of 2 pi at 1 rad/s in between.
  EXPECT_GT(t_stuck, 3 * 3.0 + 2 * 2 * core::kPi - 1.0);
  EXPECT_LT(pose.x, 2.5);
}

std::string plannerError(const char* json) {
  const core::Json j = core::Json::parse(json);
  return test_support::errorOf([&] { core::readComponentParams<NavigatorParams>(&j, "nav.json", "planner."); });
}

TEST(NavigatorParams, CrossFieldRulesAreLoadTimeErrors) {
  EXPECT_EQ(plannerError(R"({"dwa": {"min_v_mps": 0.5, "max_v_mps": 0.5}})"), "(no error)");
  EXPECT_EQ(plannerError(R"({"dwa": {"min_v_mps": 0.6, "max_v_mps": 0.5}})"),
            "nav.json: planner.dwa.min_v_mps = 0.6 must not exceed planner.dwa.max_v_mps = 0.5");
  EXPECT_EQ(plannerError(R"({"dwa": {"sim_dt_s": 0.5, "horizon_s": 0.2}})"),
            "nav.json: planner.dwa.sim_dt_s = 0.5 must not exceed planner.dwa.horizon_s = 0.2");
  // Enumerated choices keep the string choice's error.
  EXPECT_EQ(plannerError(R"({"footprint": {"shape": "oval"}})"),
            "nav.json: planner.footprint.shape = \"oval\" is not one of: rectangle, circle");
  EXPECT_EQ(plannerError(R"({"dwa": {"sampling": "grid"}})"),
            "nav.json: planner.dwa.sampling = \"grid\" is not one of: fan, rectangle");
}

TEST(BarnScore, MatchesHandComputedValuesOnBothScales) {
  // Reference path 10 m: OT = 5 s; run.py's scale clips times to [10 s, 40 s].
  EXPECT_DOUBLE_EQ(barnScore(true, 5.0, 10.0, 2.0), 0.5);
  EXPECT_DOUBLE_EQ(barnScore(true, 10.0, 10.0, 2.0), 0.5);
  EXPECT_DOUBLE_EQ(barnScore(true, 20.0, 10.0, 2.0), 0.25);
  EXPECT_DOUBLE_EQ(barnScore(true, 40.0, 10.0, 2.0), 0.125);
  EXPECT_DOUBLE_EQ(barnScore(true, 90.0, 10.0, 2.0), 0.125);
  EXPECT_DOUBLE_EQ(barnScore(false, 20.0, 10.0, 2.0), 0.0);
  // The published baselines' scale clips to [20 s, 40 s]: at most 0.25.
  EXPECT_DOUBLE_EQ(barnScore(true, 5.0, 10.0, 4.0), 0.25);
  EXPECT_DOUBLE_EQ(barnScore(true, 15.0, 10.0, 4.0), 0.25);
  EXPECT_DOUBLE_EQ(barnScore(true, 25.0, 10.0, 4.0), 0.2);
  EXPECT_DOUBLE_EQ(barnScore(true, 90.0, 10.0, 4.0), 0.125);
  EXPECT_DOUBLE_EQ(barnScore(false, 25.0, 10.0, 4.0), 0.0);
  // 12.4 m, 33.47 s: OT = 6.2, 6.2 / 33.47 on both (33.47 s is past 4 OT = 24.8 s).
  EXPECT_NEAR(barnScore(true, 33.47, 12.4, 2.0), 6.2 / 33.47, 1e-12);
  EXPECT_NEAR(barnScore(true, 33.47, 12.4, 4.0), 6.2 / 33.47, 1e-12);
}

}  // namespace
}  // namespace carbench::planning
