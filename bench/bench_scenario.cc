// bench_scenario: the full closed loop (physics, sensors, estimator, controller, scoring) on
// the standard track. Items/second is simulated seconds per wall second: the real-time factor.
// The scenario is parsed outside the timed region; one iteration is one whole run.
#include <benchmark/benchmark.h>

#include <cstdlib>

#include "control/controller.h"
#include "scenario/runner.h"
#include "scenario/scenario.h"

namespace carbench::scenario {
namespace {

void BM_StandardTrack(benchmark::State& state, const std::string& controller) {
  const std::string file = std::string(CARBENCH_BENCH_DATA_DIR) + "/scenarios/standard_track.json";
  const Scenario s = loadScenario(file, {"controller.type=\"" + controller + "\""});
  double simulated = 0.0;
  RunResult last;
  for (auto _ : state) {
    last = runScenario(s, s.seed);
    simulated += last.sim_time_s;
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(simulated));
  state.counters["sim_s_per_wall_s"] = benchmark::Counter(simulated, benchmark::Counter::kIsRate);
  state.counters["lateral_rms_m"] = last.metrics["lateral_rms_m"];
  state.counters["cmd_jitter_std"] = last.metrics["cmd_jitter_std_rad_s"];
  state.counters["pass"] = last.pass ? 1 : 0;
  state.SetLabel(controller);
}

}  // namespace
}  // namespace carbench::scenario

int main(int argc, char** argv) {
  setenv("CARBENCH_DATA_DIR", CARBENCH_BENCH_DATA_DIR, 0);
  for (const auto& c : carbench::control::controllerTypes()) {
    benchmark::RegisterBenchmark(("BM_StandardTrack/" + c).c_str(), carbench::scenario::BM_StandardTrack, c)
        ->Unit(benchmark::kMillisecond)
        ->Iterations(3);
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
