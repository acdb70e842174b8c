// The closed loop: a deterministic multi-rate discrete-event loop on simulated time. After every
// physics step the runner walks its list of named tasks (scenario/run_tasks.h: physics, sensor
// delivery, estimator, estimate delivery, localization, tracker or navigator, scorer, observers),
// each running when its own schedule is due; all mutable run state lives in one RunContext
// (scenario/run_context.h). Sensors sample and deliver with their latencies (sim::Simulator); the
// estimator processes the messages delivered since its last tick and publishes an estimate; the
// controller reads the latest estimate and publishes a command compute_latency_s later; the
// driver takes it after the transport latency. A run is a pure function of (scenario, seed,
// version). A run that goes wrong ends as a failed run with a reason, never a crash.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/path.h"
#include "planning/navigator.h"
#include "scenario/metrics.h"
#include "scenario/run_observer.h"
#include "scenario/run_tasks.h"
#include "scenario/scenario.h"

namespace carbench::scenario {

// One row of trajectory.csv.
struct TrajectoryRow {
  double t = 0.0;
  core::Pose2 truth, estimate, reference;
  double cmd_v = 0.0, cmd_omega = 0.0;
  double lateral_error = 0.0, yaw_error = 0.0;
};

struct CriterionResult {
  Criterion criterion;
  double actual = 0.0;
  bool pass = false;
};

// How a run ended: it ran to its end (whatever its criteria say), or a component failed (the
// simulation diverged, a non-finite estimate or command, a component threw).
enum class RunStatus { kOk, kFailed };
// "ok" | "failed", as written in result.json.
const char* runStatusName(RunStatus status);

struct RunResult {
  std::string scenario;
  std::int64_t seed = 0;
  RunStatus status = RunStatus::kOk;
  std::string reason;  // why the run failed (empty when it ran)
  // Goal mode: success, collision, timeout, stuck or no_path, and what happened (kNone and empty
  // for path following).
  planning::NavOutcome outcome = planning::NavOutcome::kNone;
  std::string outcome_reason;
  double sim_time_s = 0.0;
  double wall_time_s = 0.0;  // the only wall-clock figure; not part of the metrics
  MetricMap metrics;
  std::vector<CriterionResult> criteria;
  bool pass = false;
  core::Path path;
  std::vector<TrajectoryRow> trajectory;

  bool ok() const { return status == RunStatus::kOk; }
};

struct RunOptions {
  ProgressFn progress;
  std::vector<RunObserver*> observers;  // not owned; called in order
};

RunResult runScenario(const Scenario& scenario, std::int64_t seed, const RunOptions& options);
inline RunResult runScenario(const Scenario& scenario, std::int64_t seed, const ProgressFn& progress = {}) {
  return runScenario(scenario, seed, RunOptions{progress, {}});
}

// Builds the world and the stack of a run of `scenario` exactly as runScenario does, then stops
// before the first step: what `carbench validate` checks. A world XML, URDF or map that the run
// would reject throws core::ConfigError naming the scenario (in a run it is a failed run).
void checkRunnable(const Scenario& scenario);

// Evaluates criteria against metrics (a failed run fails every criterion).
std::vector<CriterionResult> evaluateCriteria(const std::vector<Criterion>& criteria, const MetricMap& metrics,
                                              bool run_ok);

}  // namespace carbench::scenario
