#include "scenario/runner.h"

#include <chrono>
#include <cmath>

#include <fmt/format.h>

#include "core/error.h"
#include "scenario/navigation_stage.h"
#include "scenario/run_tasks.h"
#include "sim/simulator.h"

namespace carbench::scenario {
namespace {

// The loop: after every physics step each task runs if it is due, until the duration is over or
// the run is done (ARCHITECTURE.md, "Time").
void runLoop(RunContext& ctx, const std::vector<std::unique_ptr<Task>>& tasks) {
  const core::Nanos end = core::toNanos(ctx.scenario.duration_s);
  while (ctx.sim->now() < end) {
    for (const auto& task : tasks) task->step(ctx);
    if (ctx.done()) break;
  }
}

// Builds the stack, runs the loop and finishes the tasks; a failure inside becomes a failed run.
void simulate(RunContext& ctx, const ProgressFn& progress, RunResult* result) {
  try {
    buildStack(ctx);
    const auto tasks = makeTasks(ctx, progress);
    for (const auto& t : tasks) ctx.tasks.push_back(t.get());
    runLoop(ctx, tasks);
    for (const auto& t : tasks) t->finish(ctx);
    const auto& driver = ctx.sim->driver();
    ctx.cmd_dropped_fraction = driver.published() > 0 ? static_cast<double>(driver.dropped()) / driver.published() : 0.0;
    ctx.cmd_age_mean_s = driver.meanCommandAge();
  } catch (const core::ConfigError&) {
    throw;  // bad input is not a failed run: the caller reports it with exit code 2
  } catch (const core::SimulationError& e) {
    result->status = RunStatus::kFailed;
    result->reason = e.what();
  } catch (const ComponentError& e) {
    result->status = RunStatus::kFailed;
    result->reason = e.what();
  } catch (const std::exception& e) {
    result->status = RunStatus::kFailed;
    result->reason = fmt::format("a component threw at t = {:.3f} s: {}", ctx.time(), e.what());
  }
  ctx.tasks.clear();
}

// Metrics from what the scorer recorded, plus the driver's, the localization's and the
// navigation's own figures; the trajectory rows beside them.
void score(const RunContext& ctx, RunResult* result) {
  const Scenario& sc = ctx.scenario;
  std::vector<SampleErrors> errors;
  result->metrics = computeMetrics(result->path, ctx.samples, ctx.commands, sc.scoring, &errors);
  result->metrics["cmd_dropped_fraction"] = ctx.cmd_dropped_fraction;
  result->metrics["cmd_age_mean_s"] = ctx.cmd_age_mean_s;
  if (ctx.localization) {
    for (const auto& [k, v] : slam::localizationMetrics(*ctx.localization, ctx.localization_samples, ctx.truth_map.get())) {
      result->metrics[k] = v;
    }
  }
  if (ctx.navigation) {
    ctx.navigation->addMetrics(ctx.time(), &result->metrics);
    result->outcome = ctx.navigation->outcome();
    result->outcome_reason = ctx.navigation->reason();
  }
  for (std::size_t i = 0; i < ctx.samples.size(); ++i) {
    const auto& s = ctx.samples[i];
    const auto& e = errors[i];
    result->trajectory.push_back({s.t, s.truth, s.estimate, e.reference, s.cmd_v, s.cmd_omega, e.lateral, e.yaw});
  }
}

}  // namespace

const char* runStatusName(RunStatus status) { return status == RunStatus::kOk ? "ok" : "failed"; }

std::vector<CriterionResult> evaluateCriteria(const std::vector<Criterion>& criteria, const MetricMap& metrics,
                                              bool run_ok) {
  std::vector<CriterionResult> out;
  for (const auto& c : criteria) {
    CriterionResult r{c, 0.0, false};
    if (auto it = metrics.find(c.metric); it != metrics.end()) r.actual = it->second;
    r.pass = run_ok && std::isfinite(r.actual) && (c.op == "max" ? r.actual <= c.expected : r.actual >= c.expected);
    out.push_back(r);
  }
  return out;
}

void checkRunnable(const Scenario& sc) {
  RunContext ctx(sc, sc.seed, {});
  try {
    buildStack(ctx);
    makeTasks(ctx, {});
  } catch (const core::ConfigError&) {
    throw;
  } catch (const std::exception& e) {
    throw core::ConfigError(fmt::format("scenario {}: the run cannot start: {}", sc.name, e.what()));
  }
}

RunResult runScenario(const Scenario& sc, std::int64_t seed, const RunOptions& options) {
  RunResult result;
  result.scenario = sc.name;
  result.seed = seed;
  const auto wall_start = std::chrono::steady_clock::now();  // throughput report only

  RunContext ctx(sc, seed, options.observers);
  simulate(ctx, options.progress, &result);
  result.sim_time_s = ctx.time();
  result.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  result.path = ctx.reference;

  score(ctx, &result);
  result.criteria = evaluateCriteria(sc.criteria, result.metrics, result.ok());
  result.pass = result.ok();
  for (const auto& c : result.criteria) result.pass = result.pass && c.pass;
  for (auto* o : ctx.observers) o->onFinish(result);
  return result;
}

}  // namespace carbench::scenario
