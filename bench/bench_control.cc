// bench_control: the cost of one control tick of each tracker, above all the MPC's QP solve,
// with the worst tick, not only the mean: the solve must fit the 20 ms control period.
//
// Each benchmark first drives a lagged, delayed unicycle (80 ms, tau 0.08 s: the standard
// chain) in closed loop with the controller and records the inputs of every tick; the timed loop
// then replays those inputs tick by tick (the controller's state evolves exactly as in the closed
// loop) and resets the controller, untimed, when the recording ends. Counters: worst_cpu_us is
// the slowest single tick in this thread's CPU time (what the controller costs), worst_wall_us
// the slowest in wall time (includes preemption by other processes on a loaded machine);
// admm_ticks the share of MPC ticks that ran the constrained solver.
#include <benchmark/benchmark.h>

#include <chrono>
#include <ctime>
#include <cmath>
#include <deque>
#include <memory>
#include <vector>

#include "control/controller.h"
#include "control/mpc.h"
#include "core/angles.h"
#include "core/path.h"

namespace carbench::control {
namespace {

// y = a sin(2 pi x / wl) after a 1 m straight, sampled every 0.05 m of x, v m/s.
core::Path benchPath(double a, double wl, double length, double v) {
  core::Path p;
  const double dx = 0.05;
  for (double x = 0.0; x <= length + 1e-9; x += dx) {
    core::PathPoint q;
    q.x = x;
    const double u = std::max(0.0, x - 1.0), k = 2.0 * core::kPi / wl;
    q.y = x > 1.0 ? a * std::sin(k * u) : 0.0;
    const double dy = x > 1.0 ? a * k * std::cos(k * u) : 0.0, ddy = x > 1.0 ? -a * k * k * std::sin(k * u) : 0.0;
    q.yaw = std::atan2(dy, 1.0);
    q.kappa = ddy / std::pow(1.0 + dy * dy, 1.5);
    q.s = p.points.empty() ? 0.0 : p.points.back().s + std::hypot(q.x - p.points.back().x, q.y - p.points.back().y);
    q.v = v;
    q.t = q.s / v;
    p.points.push_back(q);
  }
  return p;
}

struct Recording {
  core::Path path;
  std::vector<ControllerInput> inputs;
};

// Closed loop on a unicycle with a 4-tick command delay and a first-order lag of 0.08 s.
Recording record(Controller& c, const core::Path& path, const core::Pose2& start, double duration) {
  Recording r{path, {}};
  c.setPath(path);
  core::Pose2 pose = start;
  double v = 0.0, w = 0.0;
  std::deque<core::Twist> queue(4);
  core::Twist last;
  const double dt = 0.02;
  for (int k = 0; k < static_cast<int>(duration / dt) && !c.finished(); ++k) {
    const ControllerInput in{k * dt, pose, v, w, last.linear_x, last.angular_z};
    r.inputs.push_back(in);
    last = c.compute(in, dt);
    queue.push_back(last);
    const core::Twist u = queue.front();
    queue.pop_front();
    for (int i = 0; i < 10; ++i) {
      const double h = dt / 10, b = 1.0 - std::exp(-h / 0.08);
      v += b * (u.linear_x - v);
      w += b * (u.angular_z - w);
      pose = predictPose(pose, v, w, h);
    }
  }
  return r;
}

void runTicks(benchmark::State& state, Controller& c, const Recording& r) {
  using Clock = std::chrono::steady_clock;
  c.setPath(r.path);
  std::size_t i = 0;
  double worst = 0.0, worst_cpu = 0.0;
  const auto cpuUs = [] {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) * 1e6 + static_cast<double>(ts.tv_nsec) * 1e-3;
  };
  std::int64_t ticks = 0, admm = 0;
  auto* mpc = dynamic_cast<Mpc*>(&c);
  for (auto _ : state) {
    if (i == r.inputs.size()) {
      state.PauseTiming();
      c.setPath(r.path);
      i = 0;
      state.ResumeTiming();
    }
    const auto t0 = Clock::now();
    const double c0 = cpuUs();
    const core::Twist cmd = c.compute(r.inputs[i++], 0.02);
    worst_cpu = std::max(worst_cpu, cpuUs() - c0);
    const double us = std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
    benchmark::DoNotOptimize(cmd);
    worst = std::max(worst, us);
    ++ticks;
    if (mpc != nullptr && mpc->lastSolution().iterations > 0) ++admm;
  }
  state.SetItemsProcessed(ticks);
  state.counters["worst_wall_us"] = worst;
  state.counters["worst_cpu_us"] = worst_cpu;
  if (mpc != nullptr) state.counters["admm_ticks"] = ticks > 0 ? static_cast<double>(admm) / static_cast<double>(ticks) : 0.0;
}

std::unique_ptr<Controller> make(const core::Json& j) { return makeController(&j, "bench"); }

// The MPC tracking a sine at 0.4 m/s from on the path; range(0) = horizon in ticks.
void BM_MpcTick(benchmark::State& state) {
  const core::Json j{{"type", "mpc"}, {"horizon_s", 0.02 * static_cast<double>(state.range(0))}};
  auto c = make(j);
  const Recording r = record(*c, benchPath(0.05, 1.5, 12.0, 0.4), {0.0, 0.0, 0.0}, 40.0);
  runTicks(state, *c, r);
}
BENCHMARK(BM_MpcTick)->Arg(25)->Arg(50)->Arg(100)->Unit(benchmark::kMicrosecond);

// The MPC with its constraints active: a 0.5 m offset and tight yaw-rate limits (ADMM runs).
void BM_MpcTickConstrained(benchmark::State& state) {
  const core::Json j{{"type", "mpc"},
                     {"horizon_s", 0.02 * static_cast<double>(state.range(0))},
                     {"limits", {{"max_angular", 0.8}, {"max_angular_accel", 2.0}}}};
  auto c = make(j);
  const Recording r = record(*c, benchPath(0.3, 2.0, 8.0, 0.5), {0.0, -0.5, 0.8}, 6.0);
  runTicks(state, *c, r);
}
BENCHMARK(BM_MpcTickConstrained)->Arg(25)->Arg(50)->Arg(100)->Unit(benchmark::kMicrosecond);

// The other trackers, for comparison.
void BM_TrackerTick(benchmark::State& state) {
  static const char* types[] = {"pure_pursuit", "regulated_pure_pursuit", "stanley", "pid", "sliding_mode"};
  const core::Json j{{"type", types[state.range(0)]}};
  auto c = make(j);
  const Recording r = record(*c, benchPath(0.05, 1.5, 12.0, 0.4), {0.0, 0.0, 0.0}, 40.0);
  runTicks(state, *c, r);
  state.SetLabel(types[state.range(0)]);
}
BENCHMARK(BM_TrackerTick)->DenseRange(0, 4)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace carbench::control

BENCHMARK_MAIN();
