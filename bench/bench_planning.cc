// Navigation per control cycle: A* on a BARN-sized cluttered costmap, the costmap update from a
// scan (distance transform), and one DWA step (16 x 8 samples, 1.5 s horizon, Jackal footprint).
// The maps are built once outside the timed loops.
#include <benchmark/benchmark.h>

#include <cmath>

#include "core/occupancy_grid.h"
#include "core/random.h"
#include "planning/costmap.h"
#include "planning/dwa.h"
#include "planning/global_planner.h"

namespace {

using namespace carbench;

// A 6 m x 15 m map at 5 cm with walls left and right and BARN-like cylinder clusters (0.15 m
// lattice) in the middle 4.5 m x 9.5 m, kept clear around the start and the goal.
core::OccupancyGrid barnLikeMap() {
  core::OccupancyGrid g(120, 300, 0.05, {-5.0, -1.0, 0.0}, core::OccupancyGrid::kFree);
  core::RandomStream rng(7, "bench.planning");
  auto disc = [&g](double x, double y, double r) {
    for (int cy = 0; cy < g.height; ++cy) {
      for (int cx = 0; cx < g.width; ++cx) {
        double wx, wy;
        g.cellToWorld(cx, cy, &wx, &wy);
        if (std::hypot(wx - x, wy - y) <= r) g.at(cx, cy) = core::OccupancyGrid::kOccupied;
      }
    }
  };
  for (int i = 0; i < 40; ++i) {
    const double x = rng.uniform(-4.4, -0.1), y = rng.uniform(0.1, 9.5);
    if (std::hypot(x + 2.25, y - 3.0) < 1.0) continue;
    for (int k = 0; k < 3; ++k) disc(x + 0.15 * k, y, 0.075);
  }
  for (double y = 0.075; y < 9.6; y += 0.15) {
    disc(-4.425, y, 0.075);
    disc(-0.075, y, 0.075);
  }
  return g;
}

planning::FootprintParams jackal() {
  planning::FootprintParams f;
  f.length_m = 0.508;
  f.width_m = 0.43;
  return f;
}

void BM_AStar(benchmark::State& state) {
  const planning::Costmap cm(barnLikeMap(), jackal().inscribedRadius(), {});
  planning::GlobalPlanner planner({});
  std::int64_t expansions = 0;
  for (auto _ : state) {
    const auto r = planner.plan(cm, {-2.25, 3.0, 1.57}, {-2.25, 13.0, 1.57});
    expansions += r.expansions;
    benchmark::DoNotOptimize(r.path.points.data());
  }
  state.SetItemsProcessed(expansions);
  state.counters["expansions"] = benchmark::Counter(static_cast<double>(expansions), benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_AStar)->Unit(benchmark::kMillisecond);

void BM_CostmapScanUpdate(benchmark::State& state) {
  planning::Costmap cm(barnLikeMap(), jackal().inscribedRadius(), {});
  core::LaserScan scan;
  scan.angle_min = -2.356;
  scan.angle_increment = 4.712 / 720;
  scan.range_min = 0.1;
  scan.range_max = 25;
  core::RandomStream rng(3, "bench.scan");
  for (int i = 0; i < 720; ++i) scan.ranges.push_back(static_cast<float>(rng.uniform(0.5, 5.0)));
  for (auto _ : state) cm.updateScan(scan, {-2.25, 3.0, 1.57});
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_CostmapScanUpdate)->Unit(benchmark::kMillisecond);

// One DWA cycle at 1 m/s among the clutter. Args: rect 0 fan / 1 rectangle; track 1 adds the
// 16 path-tracking rollouts (the default) to the 16 x 8 = 128 sampled arcs, 0 arcs only.
void BM_DwaStep(benchmark::State& state) {
  const planning::Costmap cm(barnLikeMap(), jackal().inscribedRadius(), {});
  planning::GlobalPlanner planner({});
  const auto plan = planner.plan(cm, {-2.25, 3.0, 1.57}, {-2.25, 13.0, 1.57});
  planning::DwaParams p;
  p.max_v_mps = 2.0;
  p.acc_v_mps2 = 2.0;
  p.horizon_s = 1.5;
  p.v_samples = 16;
  p.omega_samples = 8;
  p.sampling = state.range(0) == 0 ? planning::DwaSampling::kFan : planning::DwaSampling::kRectangle;
  p.path_samples = state.range(1) != 0;
  const planning::DwaPlanner dwa(p, jackal());
  // Poses along the plan, so the cycle sees the clutter the car would.
  std::vector<std::pair<std::size_t, core::Pose2>> poses;
  for (std::size_t i = 20; i < plan.path.points.size(); i += 10) {
    poses.emplace_back(i, core::Pose2{plan.path.points[i].x, plan.path.points[i].y, plan.path.points[i].yaw});
  }
  std::size_t k = 0;
  std::int64_t samples = 0;
  for (auto _ : state) {
    std::size_t hint = poses[k].first;
    const auto r = dwa.compute(cm, plan.path, &hint, poses[k].second, 1.0, 0.0, 1.0, 0.0, 10.0);
    samples += r.evaluated;
    benchmark::DoNotOptimize(r.v);
    k = (k + 1) % poses.size();
  }
  state.SetItemsProcessed(samples);
}
BENCHMARK(BM_DwaStep)->ArgNames({"rect", "track"})->Args({0, 0})->Args({0, 1})->Args({1, 0})->Args({1, 1})->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
