// bench_sim: physics step, one lidar scan, and one simulated second with every sensor, on the
// flat, office, rough and one dense BARN world (barn:150).
// Items/second of BM_SimulatedSecond is the real-time factor (simulated s per wall s).
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <string_view>

#include "sim/simulator.h"

namespace carbench::sim {
namespace {

SimParams paramsFor(const char* world, bool sensors) {
  SimParams p;
  p.world.file = world;
  if (std::string_view(world).starts_with("barn:")) {
    // BARN's start (scenarios/barn.json), facing into the cylinder field.
    p.world.start_x_m = -2.25;
    p.world.start_y_m = 3.0;
    p.world.start_yaw_rad = 1.5707963267948966;
  }
  p.lidar.timing.enabled = sensors;
  p.imu.timing.enabled = sensors;
  p.jp61.timing.enabled = sensors;
  p.encoders.timing.enabled = sensors;
  p.ground_truth.timing.enabled = sensors;
  return p;
}

const char* worldArg(const benchmark::State& state) {
  static const char* worlds[] = {"flat", "office", "rough", "barn:150"};
  return worlds[state.range(0)];
}

// One physics step of the car driving a gentle curve (motor model + mj_step1/mj_step2).
// The state is restored from a snapshot every 1000 steps so the car never leaves the area
// it was measured in.
void BM_PhysicsStep(benchmark::State& state) {
  Simulator sim(paramsFor(worldArg(state), false), 1);
  sim.setWheelTargets({{8.0, 10.0}});
  sim.advance(0.5);
  const mjModel* m = sim.model();
  mjData* d = sim.mutableData();
  std::vector<mjtNum> qpos(d->qpos, d->qpos + m->nq), qvel(d->qvel, d->qvel + m->nv);
  std::int64_t steps = 0;
  for (auto _ : state) {
    for (int i = 0; i < 1000; ++i) sim.step();
    std::copy(qpos.begin(), qpos.end(), d->qpos);
    std::copy(qvel.begin(), qvel.end(), d->qvel);
    steps += 1000;
  }
  state.SetItemsProcessed(steps);
  state.SetLabel(worldArg(state));
}
BENCHMARK(BM_PhysicsStep)->Arg(0)->Arg(1)->Arg(2)->Arg(3)->Unit(benchmark::kMicrosecond);

// One full 360-beam scan cast at one instant.
void BM_LidarScan(benchmark::State& state) {
  Simulator sim(paramsFor(worldArg(state), true), 1);
  sim.advance(0.2);
  for (auto _ : state) {
    auto scan = sim.lidar().scanNow(sim.model(), sim.data(), sim.time());
    benchmark::DoNotOptimize(scan.ranges.data());
  }
  state.SetItemsProcessed(state.iterations());
  state.SetLabel(worldArg(state));
}
BENCHMARK(BM_LidarScan)->Arg(0)->Arg(1)->Arg(3)->Unit(benchmark::kMicrosecond);

// One simulated second with every sensor running and commands at 50 Hz.
void BM_SimulatedSecond(benchmark::State& state) {
  const SimParams p = paramsFor(worldArg(state), true);
  std::int64_t seconds = 0;
  for (auto _ : state) {
    state.PauseTiming();
    auto sim = std::make_unique<Simulator>(p, 1);
    core::PeriodicSchedule cmd(50.0, 0.0);
    state.ResumeTiming();
    while (sim->now() < core::kNanosPerSecond) {
      if (cmd.due(sim->now())) {
        cmd.advance();
        sim->publish({sim->time(), 0.4, 0.5});
      }
      sim->step();
      benchmark::DoNotOptimize(sim->takeDelivered());
    }
    ++seconds;
  }
  state.SetItemsProcessed(seconds);
  state.SetLabel(worldArg(state));
}
BENCHMARK(BM_SimulatedSecond)->Arg(0)->Arg(1)->Arg(2)->Arg(3)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace carbench::sim

int main(int argc, char** argv) {
  // Benchmarks find the shipped worlds from any folder.
  setenv("CARBENCH_DATA_DIR", CARBENCH_BENCH_DATA_DIR, 0);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
