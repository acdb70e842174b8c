#include "scenario/run_tasks.h"

#include <cmath>

#include <fmt/format.h>

#include "control/controller.h"
#include "estimation/estimator.h"
#include "planning/trajectory.h"
#include "scenario/navigation_stage.h"
#include "sim/simulator.h"
#include "sim/world_map.h"

namespace carbench::scenario {
namespace {

bool finite(const core::Pose2& p) { return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.yaw); }

const core::LaserScan* asScan(const core::SensorMessage& m) { return std::get_if<core::LaserScan>(&m); }

// MuJoCo steps; the simulator samples its sensors and applies the driver's command.
class PhysicsTask : public Task {
 public:
  PhysicsTask() : Task("physics") {}
  void run(RunContext& ctx) override {
    ctx.sim->step();
    ctx.now = ctx.sim->now();
  }
};

// Messages whose latency has passed reach every task.
class SensorDeliveryTask : public Task {
 public:
  SensorDeliveryTask() : Task("sensor_delivery") {}
  void run(RunContext& ctx) override {
    ctx.sim->takeDelivered(delivered_);
    for (const auto& m : delivered_) ctx.deliver(m);
  }

 private:
  std::vector<core::SensorMessage> delivered_;  // kept: its capacity is reused every step
};

// Processes the messages queued since its last tick and publishes an estimate that becomes
// available estimator.latency_s later.
class EstimatorTask : public Task {
 public:
  explicit EstimatorTask(const EstimatorTiming& timing)
      : Task("estimator", timing.rate_hz, timing.phase_s), latency_(core::toNanos(timing.latency_s)) {}
  void onMessage(RunContext& ctx, const core::SensorMessage& m) override {
    if (estimation::accepts(*ctx.estimator, m)) inbox_.push_back(m);
  }
  void onCommand(RunContext& ctx, const core::Twist& cmd) override { ctx.estimator->onCommand(cmd); }
  void run(RunContext& ctx) override {
    for (const auto& m : inbox_) estimation::deliver(*ctx.estimator, m);
    inbox_.clear();
    const core::Odometry e = ctx.estimator->estimate(ctx.time());
    if (!finite(e.pose) || !std::isfinite(e.linear_x) || !std::isfinite(e.angular_z)) {
      throw ComponentError(fmt::format("estimator produced a non-finite estimate at t = {:.3f} s", ctx.time()));
    }
    ctx.estimates_in_flight.emplace_back(ctx.now + latency_, e);
  }

 private:
  core::Nanos latency_;
  std::vector<core::SensorMessage> inbox_;
};

// Estimates whose latency has passed become the controller's.
class EstimateDeliveryTask : public Task {
 public:
  EstimateDeliveryTask() : Task("estimate_delivery") {}
  void run(RunContext& ctx) override {
    auto& queue = ctx.estimates_in_flight;
    while (!queue.empty() && queue.front().first <= ctx.now) {
      ctx.estimate = queue.front().second;
      queue.pop_front();
      ctx.publishEstimate(ctx.estimate);
    }
  }
};

// SLAM or AMCL on the delivered scans and the published estimates; publishes map -> odom.
class LocalizationTask : public Task {
 public:
  LocalizationTask() : Task("localization") {}
  void onMessage(RunContext& ctx, const core::SensorMessage& m) override {
    if (const auto* scan = asScan(m)) ctx.localization->onScan(*scan);
  }
  void onEstimate(RunContext& ctx, const core::Odometry& e) override { ctx.localization->onOdometry(e); }
  void finish(RunContext& ctx) override { ctx.localization->finish(); }
  void run(RunContext&) override {}
};

// A controller tick: after the start delay the command comes from command(), before it the car
// is held at zero; the command is stamped compute_latency_s after the tick.
class ControlTask : public Task {
 public:
  ControlTask(const char* name, const ControllerTiming& timing)
      : Task(name, timing.rate_hz, timing.phase_s), compute_latency_s_(timing.compute_latency_s) {}
  void run(RunContext& ctx) override {
    const double t = ctx.time();
    core::Twist cmd{t + compute_latency_s_, 0.0, 0.0};
    if (ctx.started()) {
      const core::Twist c = command(ctx);
      if (!std::isfinite(c.linear_x) || !std::isfinite(c.angular_z)) {
        throw ComponentError(fmt::format("controller produced a non-finite command at t = {:.3f} s", t));
      }
      cmd.linear_x = c.linear_x;
      cmd.angular_z = c.angular_z;
      afterCommand(ctx);
    }
    ctx.publishCommand(cmd);
  }

 protected:
  virtual core::Twist command(RunContext& ctx) = 0;
  virtual void afterCommand(RunContext&) {}

 private:
  double compute_latency_s_;
};

// planner.type "path_follow": the scenario's path, and the controller tracking it on the latest
// estimate (map frame when localization drives it).
class TrackerTask : public ControlTask {
 public:
  TrackerTask(const PathFollowParams&, RunContext& ctx)
      : ControlTask("tracker", ctx.scenario.controller_timing), dt_(1.0 / ctx.scenario.controller_timing.rate_hz),
        use_map_frame_(ctx.scenario.localization_use.use_for_control) {
    const Scenario& sc = ctx.scenario;
    ctx.setReference(planning::generatePath(sc.path));
    ctx.tracker = control::makeController(&sc.controller, sc.source);
    ctx.tracker->setPath(ctx.schedule);
  }

 protected:
  core::Twist command(RunContext& ctx) override {
    const core::Odometry& e = ctx.estimate;
    const core::Pose2 pose = (ctx.localization && use_map_frame_) ? ctx.localization->mapToOdom().compose(e.pose) : e.pose;
    const control::ControllerInput in{ctx.time(), pose, e.linear_x, e.angular_z, ctx.command.linear_x, ctx.command.angular_z};
    return ctx.tracker->compute(in, dt_);
  }
  void afterCommand(RunContext& ctx) override {
    if (ctx.tracker->finished() && !ctx.path_done_at) ctx.path_done_at = ctx.now;
  }

 private:
  double dt_;
  bool use_map_frame_;
};

// planner.type "navigation" (goal mode): the navigation stage (costmap, A*, DWA) on the latest
// estimate and the delivered scans; its initial global plan is the reference path.
class NavigatorTask : public ControlTask {
 public:
  NavigatorTask(const planning::NavigatorParams& params, RunContext& ctx)
      : ControlTask("navigator", ctx.scenario.controller_timing) {
    ctx.navigation = std::make_unique<NavigationStage>(ctx.scenario, params, *ctx.sim);
    ctx.setReference(ctx.navigation->referencePath());
  }
  void onMessage(RunContext& ctx, const core::SensorMessage& m) override {
    if (const auto* scan = asScan(m)) ctx.navigation->onScan(*scan);
  }

 protected:
  core::Twist command(RunContext& ctx) override { return ctx.navigation->compute(ctx.time(), ctx.estimate, ctx.command); }
};

// Samples truth, estimate and command for the metrics while the path is being tracked, records
// every published command, and lets the navigation stage judge its outcome from the truth.
class ScorerTask : public Task {
 public:
  explicit ScorerTask(const Scenario& sc) : Task("scorer", sc.scoring.sample_rate_hz, sc.controller_timing.start_delay_s) {}
  void onCommand(RunContext& ctx, const core::Twist& cmd) override {
    if (ctx.started() && !ctx.path_done_at) ctx.commands.push_back({ctx.time(), cmd.linear_x, cmd.angular_z});
  }
  void run(RunContext& ctx) override {
    if (ctx.path_done_at) return;
    const Sample s = sample(ctx);
    ctx.samples.push_back(s);
    if (ctx.localization) ctx.localization_samples.push_back({s.t, s.truth, s.estimate});
    if (ctx.navigation) ctx.navigation->observe(s.t, s.truth, s.obstacle_contacts);
  }

 private:
  static Sample sample(RunContext& ctx) {
    const core::GroundTruth gt = ctx.sim->truth();
    Sample s;
    s.t = ctx.time();
    s.truth = gt.pose;
    s.truth_q = gt.orientation;
    s.estimate = ctx.estimator->estimate(s.t).pose;
    if (ctx.localization) s.estimate = ctx.localization->mapToOdom().compose(s.estimate);
    s.cmd_v = ctx.command.linear_x;
    s.cmd_omega = ctx.command.angular_z;
    s.saturated = ctx.sim->motorSaturated();
    const sim::Simulator::ContactSummary contacts = ctx.sim->takeContacts();
    s.obstacle_contacts = contacts.peak;
    s.contact_starts = contacts.starts;
    return s;
  }
};

// The run's observers (video, bag, ...): every event, and after every step a view of the stack.
class ObserversTask : public Task {
 public:
  ObserversTask() : Task("observers") {}
  void onMessage(RunContext& ctx, const core::SensorMessage& m) override {
    for (auto* o : ctx.observers) o->onMessage(ctx.time(), m);
    if (const auto* scan = asScan(m)) last_scan_ = *scan;
  }
  void onEstimate(RunContext& ctx, const core::Odometry& e) override {
    for (auto* o : ctx.observers) o->onEstimate(ctx.time(), e);
  }
  void onCommand(RunContext& ctx, const core::Twist& cmd) override {
    for (auto* o : ctx.observers) o->onCommand(cmd);
  }
  void run(RunContext& ctx) override {
    StackView view;
    view.estimate = &ctx.estimate;
    view.command = &ctx.command;
    view.last_scan = last_scan_ ? &*last_scan_ : nullptr;
    view.estimator = ctx.estimator.get();
    if (ctx.localization) {
      view.localization = ctx.localization.get();
      view.map_to_odom = ctx.localization->mapToOdom();
    }
    if (ctx.tracker) view.lookahead = ctx.tracker->debug().lookahead;
    for (auto* o : ctx.observers) o->onStep(*ctx.sim, view);
  }

 private:
  std::optional<core::LaserScan> last_scan_;
};

// The caller's progress callback, once per simulated second.
class ProgressTask : public Task {
 public:
  ProgressTask(ProgressFn progress, double duration_s)
      : Task("progress", 1.0, 1.0), progress_(std::move(progress)), duration_s_(duration_s) {}
  void run(RunContext& ctx) override { progress_(ctx.time(), duration_s_); }

 private:
  ProgressFn progress_;
  double duration_s_;
};

void buildLocalization(RunContext& ctx) {
  const Scenario& sc = ctx.scenario;
  ctx.truth_map = std::make_unique<core::OccupancyGrid>(sim::worldOccupancyGrid(ctx.sim->model()));
  const slam::LocalizationInputs inputs{ctx.truth_map.get(), static_cast<std::uint64_t>(ctx.seed), ctx.start,
                                        ctx.sim->lidarMount()};
  ctx.localization = std::make_unique<slam::LocalizationStage>(sc.localization, sc.source, inputs);
}

}  // namespace

const PlannerTable& plannerTable() {
  static const PlannerTable table("planner", "path_follow", {
      PlannerTable::row<TrackerTask, PathFollowParams>("path_follow", "the controller tracks the scenario's path"),
      PlannerTable::row<NavigatorTask, planning::NavigatorParams>(
          "navigation", "costmap, A* global plan and DWA local planner to the scenario's goal (the default with a goal)"),
  });
  return table;
}

void buildStack(RunContext& ctx) {
  const Scenario& sc = ctx.scenario;
  const auto& world = sc.sim.world;
  ctx.start = {world.start_x_m, world.start_y_m, world.start_yaw_rad};
  ctx.estimate.pose = ctx.start;
  ctx.sim = std::make_unique<sim::Simulator>(sc.sim, static_cast<std::uint64_t>(ctx.seed), sc.source);
  ctx.planner = plannerTable().make(&sc.planner, sc.source, "planner.", ctx);
  const estimation::CarNominal nominal{sc.sim.car.geometry.wheel_radius_m, sc.sim.car.nominalTrack(),
                                       sc.sim.encoders.ticks_per_rev};
  ctx.estimator = estimation::makeEstimator(&sc.estimator, sc.source, nominal);
  ctx.estimator->reset(ctx.start, 0.0);
  for (auto* o : ctx.observers) o->onStart(sc, *ctx.sim, ctx.schedule);
  if (sc.localizes()) buildLocalization(ctx);
}

std::vector<std::unique_ptr<Task>> makeTasks(RunContext& ctx, ProgressFn progress) {
  const Scenario& sc = ctx.scenario;
  std::vector<std::unique_ptr<Task>> tasks;
  tasks.push_back(std::make_unique<PhysicsTask>());
  tasks.push_back(std::make_unique<SensorDeliveryTask>());
  tasks.push_back(std::make_unique<EstimatorTask>(sc.estimator_timing));
  tasks.push_back(std::make_unique<EstimateDeliveryTask>());
  if (ctx.localization) tasks.push_back(std::make_unique<LocalizationTask>());
  tasks.push_back(std::move(ctx.planner));
  tasks.push_back(std::make_unique<ScorerTask>(sc));
  if (!ctx.observers.empty()) tasks.push_back(std::make_unique<ObserversTask>());
  if (progress) tasks.push_back(std::make_unique<ProgressTask>(std::move(progress), sc.duration_s));
  return tasks;
}

}  // namespace carbench::scenario
