// SLAM benchmarks: ICP per 360-beam scan (ours vs stock PCL), the correlative matcher (front end
// and wide loop window), Scan Context descriptor + query against 1000 keyframes, pose-graph
// optimization of the shipped g2o graphs, and the three shared laser logs end to end (when the
// data folder is present; CARBENCH_SLAM_DATA_DIR).
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>

#include <benchmark/benchmark.h>

#include "core/angles.h"
#include "slam/carmen.h"
#include "slam/correlative_matcher.h"
#include "slam/icp.h"
#include "slam/lidar_slam.h"
#include "slam/pcl_icp.h"
#include "slam/pose_graph.h"
#include "slam/scan_context.h"

namespace {

using namespace carbench;

// A room with inner walls, ray-cast: 360 beams over 360 degrees, up to 12 m.
struct Seg {
  double x0, y0, x1, y1;
};
const Seg kRoom[] = {{-4, -3, 4, -3}, {4, -3, 4, 3}, {4, 3, -4, 3}, {-4, 3, -4, -3}, {-1, -3, -1, -1.5},
                     {2, 3, 2, 1},    {-4, 1, -2.5, 1}, {1.5, -1, 2.5, -1}, {2.5, -1, 2.5, -2}};

core::LaserScan cast(const core::Pose2& pose, int beams = 360) {
  core::LaserScan s;
  s.angle_min = -core::kPi;
  s.angle_increment = 2 * core::kPi / beams;
  s.range_min = 0.05;
  s.range_max = 12.0;
  for (int i = 0; i < beams; ++i) {
    const double a = pose.yaw + s.angle_min + i * s.angle_increment;
    const double dx = std::cos(a), dy = std::sin(a);
    double best = INFINITY;
    for (const auto& g : kRoom) {
      const double ex = g.x1 - g.x0, ey = g.y1 - g.y0, den = dx * ey - dy * ex;
      if (std::abs(den) < 1e-12) continue;
      const double wx = g.x0 - pose.x, wy = g.y0 - pose.y;
      const double t = (wx * ey - wy * ex) / den, u = (wx * dy - wy * dx) / den;
      if (t > 0 && u >= 0 && u <= 1 && t < best) best = t;
    }
    s.ranges.push_back(static_cast<float>(best));
  }
  return s;
}

slam::Points2 rawPoints(const core::Pose2& p) {
  slam::ScanFilterParams f;
  f.voxel_m = 0.0;
  return slam::scanToPoints(cast(p), f);
}

const core::Pose2 kA{0.3, -0.2, 0.1}, kB{0.4, -0.15, 0.13};

// Ours: SE(2) point-to-line; the target (tree + normals) is built once per keyframe.
void BM_IcpPointToLine(benchmark::State& state) {
  const auto target_pts = rawPoints(kA), source = rawPoints(kB);
  const slam::IcpTarget target(target_pts);
  slam::IcpParams p;
  for (auto _ : state) benchmark::DoNotOptimize(target.align(source, {}, p));
  state.SetItemsProcessed(state.iterations());
  state.counters["source_points"] = static_cast<double>(source.size());
}
BENCHMARK(BM_IcpPointToLine)->Unit(benchmark::kMillisecond);

// Ours including the target build (a scan-to-scan use without reuse).
void BM_IcpPointToLineWithTargetBuild(benchmark::State& state) {
  const auto target_pts = rawPoints(kA), source = rawPoints(kB);
  slam::IcpParams p;
  for (auto _ : state) {
    const slam::IcpTarget target(target_pts);
    benchmark::DoNotOptimize(target.align(source, {}, p));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_IcpPointToLineWithTargetBuild)->Unit(benchmark::kMillisecond);

// The front end's correlative search: grid (+3 pooled levels) built per keyframe, then one
// match per scan within +-0.3 m / +-0.35 rad.
void BM_CorrelativeFrontEnd(benchmark::State& state) {
  const auto target_pts = rawPoints(kA), source = rawPoints(kB);
  const bool with_build = state.range(0) != 0;
  const slam::CorrelativeGrid shared(target_pts, slam::CorrelativeParams{}, 3);
  for (auto _ : state) {
    if (with_build) {
      const slam::CorrelativeGrid grid(target_pts, slam::CorrelativeParams{}, 3);
      benchmark::DoNotOptimize(grid.match(source, {}, {0.3, 0.35}));
    } else {
      benchmark::DoNotOptimize(shared.match(source, {}, {0.3, 0.35}));
    }
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_CorrelativeFrontEnd)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// The wide loop verification: +-4 m / +-0.5 rad on a 0.1 m grid, pruned below 0.55.
void BM_CorrelativeLoopWindow(benchmark::State& state) {
  const auto target_pts = rawPoints(kA), source = rawPoints({1.5, 0.8, 0.4});
  slam::CorrelativeParams p;
  p.resolution_m = 0.1;
  for (auto _ : state) {
    const slam::CorrelativeGrid grid(target_pts, p, 6);
    benchmark::DoNotOptimize(grid.match(source, kA.between({1.5, 0.8, 0.4}), {4.0, 0.5}, 0.55));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_CorrelativeLoopWindow)->Unit(benchmark::kMillisecond);

// Baseline: stock pcl::IterativeClosestPoint + TransformationEstimation2D, 20 iterations.
void BM_IcpPclBaseline(benchmark::State& state) {
  const auto target_pts = rawPoints(kA), source = rawPoints(kB);
  for (auto _ : state) benchmark::DoNotOptimize(slam::pclIcp(source, target_pts, {}, 20, 0.5));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_IcpPclBaseline)->Unit(benchmark::kMillisecond);

void BM_ScanContextDescriptorAndQuery(benchmark::State& state) {
  slam::ScanContextParams p;
  p.rebuild_every = 100000;  // build the tree once below
  slam::ScanContextDatabase db(p);
  const int n = static_cast<int>(state.range(0));
  for (int i = 0; i < n; ++i) {
    const core::Pose2 pose{-3.0 + 6.0 * (i % 37) / 37.0, -2.0 + 4.0 * (i % 23) / 23.0, 0.1 * i};
    db.add(i, static_cast<double>(i), slam::makeScanContext(rawPoints(pose), p));
  }
  db.add(n, n, slam::makeScanContext(rawPoints({0, 0, 0}), p));  // fills up to the rebuild
  p.rebuild_every = 1;
  slam::ScanContextDatabase indexed(p);
  for (int i = 0; i < n; ++i) {
    const core::Pose2 pose{-3.0 + 6.0 * (i % 37) / 37.0, -2.0 + 4.0 * (i % 23) / 23.0, 0.1 * i};
    indexed.add(i, static_cast<double>(i), slam::makeScanContext(rawPoints(pose), p));
  }
  const auto query_pts = rawPoints({0.1, 0.05, 1.0});
  for (auto _ : state) {
    const auto sc = slam::makeScanContext(query_pts, p);
    benchmark::DoNotOptimize(indexed.query(sc, 1e9, 1));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_ScanContextDescriptorAndQuery)->Arg(1000)->Unit(benchmark::kMillisecond);

// The public SLAM data beside the repository (../shared/data/slam), or $CARBENCH_SLAM_DATA_DIR.
std::string dataDir() {
  const char* e = std::getenv("CARBENCH_SLAM_DATA_DIR");
  return e ? e : CARBENCH_BENCH_DATA_DIR "/../shared/data/slam";
}

void BM_PoseGraph(benchmark::State& state, const std::string& name) {
  const std::string file = dataDir() + "/posegraph/" + name;
  if (!std::filesystem::exists(file)) {
    state.SkipWithError("data not present");
    return;
  }
  const slam::PoseGraph g0 = slam::readG2o(file);
  slam::PoseGraphSummary s;
  for (auto _ : state) {
    state.PauseTiming();
    slam::PoseGraph g = g0;
    state.ResumeTiming();
    s = slam::optimizePoseGraph(g);
  }
  state.counters["final_cost"] = s.final_cost;
  state.counters["iterations"] = s.iterations;
  state.counters["converged"] = s.converged ? 1 : 0;
}
BENCHMARK_CAPTURE(BM_PoseGraph, intel, std::string("input_INTEL_g2o.g2o"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_PoseGraph, m3500, std::string("input_M3500_g2o.g2o"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_PoseGraph, manhattan_olson3500, std::string("manhattanOlson3500_g2o.g2o"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_PoseGraph, sesync_mit, std::string("sesync_MIT.g2o"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_PoseGraph, sesync_csail, std::string("sesync_CSAIL.g2o"))->Unit(benchmark::kMillisecond);

// A shared log end to end (read once, outside the timed loop); the issue-15 speed target is
// x_real_time >= 50 on each.
void BM_LogEndToEnd(benchmark::State& state, const std::string& name) {
  const std::string file = dataDir() + "/laser_logs/" + name;
  if (!std::filesystem::exists(file)) {
    state.SkipWithError("data not present");
    return;
  }
  const slam::CarmenLog log = slam::readCarmen(file);
  const double duration = log.scans.back().scan.stamp - log.scans.front().scan.stamp;
  std::size_t loops = 0;
  int fallbacks = 0;
  for (auto _ : state) {
    slam::LidarSlam s{slam::SlamParams{}};
    for (const auto& sc : log.scans) s.addScan(sc.scan, sc.odom);
    s.finish();
    benchmark::DoNotOptimize(s.buildMap());
    loops = s.loops().size();
    fallbacks = s.stats().icp_failures;
  }
  state.counters["log_s"] = duration;
  state.counters["loop_closures"] = static_cast<double>(loops);
  state.counters["icp_fallbacks"] = fallbacks;
  state.counters["x_real_time"] = benchmark::Counter(duration * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(log.scans.size()));
}
BENCHMARK_CAPTURE(BM_LogEndToEnd, intel, std::string("intel.clf.xz"))->Unit(benchmark::kSecond)->Iterations(1);
BENCHMARK_CAPTURE(BM_LogEndToEnd, fr079, std::string("fr079.clf.xz"))->Unit(benchmark::kSecond)->Iterations(1);
BENCHMARK_CAPTURE(BM_LogEndToEnd, mit_csail, std::string("mit-csail.clf.xz"))->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
