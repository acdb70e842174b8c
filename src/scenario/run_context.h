// The state of one closed-loop run and the tasks that advance it.
//
// The runner is a deterministic discrete-event loop on simulated time (ARCHITECTURE.md, "Time"):
// after every physics step it walks a fixed list of named tasks, and each task runs when its own
// periodic schedule (rate, phase) is due. Everything a run changes lives in one RunContext
// (Drake's Context idea): the simulator, the stack's components, the signals between them and
// what the scorer records. Tasks keep only their own schedule and private buffers, so a task can
// be added, removed or replayed without touching the others.
//
// Tasks talk through three kinds of event, fanned out by the context to every task in list order:
// a sensor message delivered to the stack, an estimate becoming available to the controller, and
// a command published by the controller. These mirror the RunObserver hooks; observers are one
// task among the others.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "core/messages.h"
#include "core/occupancy_grid.h"
#include "core/path.h"
#include "core/sliding_queue.h"
#include "core/time.h"
#include "scenario/metrics.h"
#include "scenario/run_observer.h"
#include "scenario/scenario.h"
#include "slam/localization.h"

namespace carbench::control {
class Controller;
}
namespace carbench::estimation {
class Estimator;
}
namespace carbench::sim {
class Simulator;
}

namespace carbench::scenario {

class NavigationStage;
class Task;

// A component failure (a non-finite estimate or command), turned into a failed run whose reason
// names the component.
class ComponentError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct RunContext {
  RunContext(const Scenario& scenario, std::int64_t seed, std::vector<RunObserver*> observers);
  ~RunContext();
  RunContext(const RunContext&) = delete;
  RunContext& operator=(const RunContext&) = delete;

  const Scenario& scenario;
  const std::int64_t seed;
  const std::vector<RunObserver*> observers;  // not owned

  // The world and the stack. Built once before the loop (buildStack); what a mode does not use
  // stays null: `tracker` in path mode, `navigation` in goal mode, `localization` with SLAM/AMCL.
  std::unique_ptr<sim::Simulator> sim;
  std::unique_ptr<estimation::Estimator> estimator;
  std::unique_ptr<control::Controller> tracker;
  std::unique_ptr<NavigationStage> navigation;
  std::unique_ptr<slam::LocalizationStage> localization;
  std::unique_ptr<Task> planner;  // the planner's task (plannerTable()), until makeTasks takes it
  std::unique_ptr<core::OccupancyGrid> truth_map;  // the world's ground truth (localization scoring, AMCL's default map)
  core::Path reference;  // the scored reference path (world frame, path clock)
  core::Path schedule;   // the same with its clock shifted by the start delay (what the tracker follows)
  core::Pose2 start;     // the car's start pose

  // Signals between tasks.
  core::Nanos now = 0;       // simulated time of the current step
  core::Odometry estimate;   // latest estimate available to the controller (odom frame)
  core::Twist command;       // last command published
  core::SlidingQueue<std::pair<core::Nanos, core::Odometry>> estimates_in_flight;  // (available at, estimate)

  // What the scorer records.
  std::vector<Sample> samples;
  std::vector<CommandSample> commands;
  std::vector<slam::LocalizationSample> localization_samples;
  std::optional<core::Nanos> path_done_at;  // when the tracker reached the end of its path
  double cmd_dropped_fraction = 0.0;        // the driver queue's statistics, read after the loop
  double cmd_age_mean_s = 0.0;

  double time() const { return core::toSeconds(now); }
  // Sets the scored reference path and the schedule the car follows (its clock shifted by the
  // start delay, when the car may move).
  void setReference(core::Path path);
  // The car may move (the start delay is over).
  bool started() const;
  // The run ends: half a second after the path was completed (the car has stopped), or once
  // navigation has an outcome.
  bool done() const;

  // Event fan-out to every task, in list order.
  void deliver(const core::SensorMessage& message);
  void publishEstimate(const core::Odometry& estimate);
  void publishCommand(const core::Twist& command);
  std::vector<Task*> tasks;  // set by the runner; not owned
};

// One stage of the loop. A rate of 0 runs the task after every physics step; otherwise it runs
// at its ticks phase + k / rate, once per tick (a tick that falls between two physics steps runs
// at the first step after it).
class Task {
 public:
  explicit Task(std::string name, double rate_hz = 0.0, double phase_s = 0.0);
  virtual ~Task() = default;

  const std::string& name() const { return name_; }
  // Runs the task if it is due at ctx.now.
  void step(RunContext& ctx);

  virtual void onMessage(RunContext& /*ctx*/, const core::SensorMessage& /*message*/) {}
  virtual void onEstimate(RunContext& /*ctx*/, const core::Odometry& /*estimate*/) {}
  virtual void onCommand(RunContext& /*ctx*/, const core::Twist& /*command*/) {}
  // Once after the loop, when it ended without a component failure.
  virtual void finish(RunContext& /*ctx*/) {}

 protected:
  virtual void run(RunContext& ctx) = 0;

 private:
  std::string name_;
  bool every_step_;
  core::PeriodicSchedule schedule_;
};

}  // namespace carbench::scenario
