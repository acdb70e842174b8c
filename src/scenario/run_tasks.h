// The stages of a closed-loop run, in the order the runner walks them after every physics step:
//
//   physics            every step   MuJoCo steps; the simulator samples its sensors and runs the driver
//   sensor_delivery    every step   messages whose latency has passed go to every task (onMessage)
//   estimator          its rate     processes the messages since its last tick, publishes an estimate
//                                   estimator.latency_s later
//   estimate_delivery  every step   estimates whose latency has passed become the controller's (onEstimate)
//   localization       events only  SLAM / AMCL on the delivered scans and estimates (map -> odom)
//   tracker | navigator  its rate   the path tracker, or in goal mode the navigator, publishes a command
//   scorer             scoring rate samples truth, estimate and command for the metrics; judges the
//                                   navigation outcome
//   observers          every step   video, bag and other artefacts (RunObserver)
//   progress           1 Hz         the caller's progress callback
//
// buildStack() makes the components in a RunContext; makeTasks() the list for it.
//
// What drives the car is the scenario's planner, a component kind like controllers and
// estimators: plannerTable() has one row per planner (path_follow: the controller tracks the
// scenario's path; navigation: costmap + A* + DWA to its goal), and each row builds its part of
// the stack into the context and is the task that publishes the commands.
#pragma once

#include <functional>
#include <memory>
#include <vector>

#include "core/registry.h"
#include "scenario/run_context.h"

namespace carbench::scenario {

// Progress callback: called about once per simulated second with the simulated time.
using ProgressFn = std::function<void(double sim_time_s, double duration_s)>;

// Builds the simulator and the stack for ctx.scenario: the reference path, the estimator, the
// tracker (path mode) or the navigation stage (goal mode), the localization stage, and tells
// the observers the run starts. Throws ConfigError on bad input, SimulationError when the model
// does not load.
void buildStack(RunContext& ctx);

// The loop's tasks for a built context, in run order (the table above); the parts a scenario
// does not use are left out. Takes the planner's task out of the context.
std::vector<std::unique_ptr<Task>> makeTasks(RunContext& ctx, ProgressFn progress);

// planner.type "path_follow" has no parameters of its own (the controller's are its).
struct PathFollowParams {
  template <class V>
  void visit(V&) {}
};

// The planners: built with the context after the simulator exists; each sets ctx.reference (and
// the schedule) and its components (ctx.tracker, or ctx.navigation).
using PlannerTable = core::ComponentTable<Task, RunContext&>;
const PlannerTable& plannerTable();

}  // namespace carbench::scenario
