#include "scenario/runner.h"

#include <chrono>
#include <cmath>
#include <deque>
#include <memory>

#include <fmt/format.h>

#include "control/controller.h"
#include "core/error.h"
#include "core/map_io.h"
#include "core/time.h"
#include "estimation/estimator.h"
#include "planning/trajectory.h"
#include "scenario/navigation_stage.h"
#include "sim/simulator.h"
#include "sim/world_map.h"
#include "slam/localization.h"

namespace carbench::scenario {
namespace {

bool finite(const core::Pose2& p) { return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.yaw); }

// A component failure with the component's name, turned into a failed run.
class ComponentError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace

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

RunResult runScenario(const Scenario& sc, std::int64_t seed, const RunOptions& options) {
  const ProgressFn& progress = options.progress;
  const auto& observers = options.observers;
  RunResult result;
  result.scenario = sc.name;
  result.seed = seed;
  const auto wall_start = std::chrono::steady_clock::now();  // throughput report only

  std::vector<Sample> samples;
  std::vector<CommandSample> commands;
  core::Nanos t_now = 0;
  std::unique_ptr<core::OccupancyGrid> truth_map, known_map;
  std::unique_ptr<slam::LocalizationStage> localization;
  std::vector<slam::LocalizationSample> loc_samples;
  double dropped_fraction = 0.0, command_age = 0.0;
  std::unique_ptr<NavigationStage> nav;
  try {
    if (!sc.goal) result.path = planning::generatePath(sc.path);
    sim::Simulator sim(sc.sim, static_cast<std::uint64_t>(seed), sc.source);
    // Goal mode: the navigation stack drives instead of the path tracker.
    if (sc.goal) {
      nav = std::make_unique<NavigationStage>(sc, sim);
      result.path = nav->referencePath();
    }
    const estimation::CarNominal nominal{sc.sim.car.geometry.wheel_radius_m, sc.sim.car.geometry.track_m,
                                         sc.sim.encoders.ticks_per_rev};
    auto estimator = estimation::makeEstimator(&sc.estimator, sc.source, nominal);
    auto controller = control::makeController(&sc.controller, sc.source);
    const core::Pose2 start{sc.sim.world.start_x_m, sc.sim.world.start_y_m, sc.sim.world.start_yaw_rad};
    estimator->reset(start, 0.0);
    // The path's clock starts when the car may move.
    core::Path path = result.path;
    for (auto& p : path.points) p.t += sc.controller_timing.start_delay_s;
    controller->setPath(path);
    for (auto* o : observers) o->onStart(sc, sim, path);

    // Localization stage (SLAM or AMCL): fed with delivered scans and the estimator's output,
    // publishes map -> odom; the controller may run on the map-frame pose.
    if (sc.localization.type != "none") {
      truth_map = std::make_unique<core::OccupancyGrid>(sim::worldOccupancyGrid(sim.model()));
      // AMCL's known map: a map_server file when the scenario names one, else the ground truth.
      if (!sc.localization.map_file.empty()) {
        known_map = std::make_unique<core::OccupancyGrid>(core::readMapYaml(sc.localization.map_file));
      }
      const auto& mount = sc.sim.lidar.mount;
      localization = std::make_unique<slam::LocalizationStage>(sc.localization, known_map ? known_map.get() : truth_map.get(),
                                                               static_cast<std::uint64_t>(seed), start,
                                                               core::Pose2{mount.x_m, mount.y_m, mount.yaw_rad});
    }

    core::PeriodicSchedule est_tick(sc.estimator_timing.rate_hz, sc.estimator_timing.phase_s);
    core::PeriodicSchedule ctl_tick(sc.controller_timing.rate_hz, sc.controller_timing.phase_s);
    core::PeriodicSchedule sample_tick(sc.scoring.sample_rate_hz, sc.controller_timing.start_delay_s);
    const core::Nanos start_delay = core::toNanos(sc.controller_timing.start_delay_s);
    const core::Nanos end = core::toNanos(sc.duration_s);
    const double ctl_dt = 1.0 / sc.controller_timing.rate_hz;
    const double max_torque = sc.sim.car.motor.max_torque_nm;

    std::vector<core::SensorMessage> inbox;
    // Estimates become available estimator latency after their tick.
    std::deque<std::pair<core::Nanos, core::Odometry>> published;
    core::Odometry latest;
    latest.pose = start;
    core::Twist last_cmd;
    core::LaserScan last_scan;
    bool have_scan = false;
    bool finished = false;
    core::Nanos finished_at = 0;
    double next_progress = 1.0;

    while (sim.now() < end) {
      sim.step();
      t_now = sim.now();
      const double t = sim.time();
      for (auto& m : sim.takeDelivered()) {
        for (auto* o : observers) o->onMessage(t, m);
        if (nav) {
          if (const auto* scan = std::get_if<core::LaserScan>(&m)) nav->onScan(*scan);
        }
        if (!observers.empty()) {
          if (const auto* scan = std::get_if<core::LaserScan>(&m)) {
            last_scan = *scan;
            have_scan = true;
          }
        }
        if (localization) {
          if (const auto* scan = std::get_if<core::LaserScan>(&m)) localization->onScan(*scan);
        }
        inbox.push_back(std::move(m));
      }

      if (est_tick.due(t_now)) {
        while (est_tick.due(t_now)) est_tick.advance();
        for (const auto& m : inbox) estimation::deliver(*estimator, m);
        inbox.clear();
        core::Odometry e = estimator->estimate(t);
        if (!finite(e.pose) || !std::isfinite(e.linear_x) || !std::isfinite(e.angular_z)) {
          throw ComponentError(fmt::format("estimator produced a non-finite estimate at t = {:.3f} s", t));
        }
        published.emplace_back(t_now + core::toNanos(sc.estimator_timing.latency_s), e);
      }
      while (!published.empty() && published.front().first <= t_now) {
        latest = published.front().second;
        published.pop_front();
        if (localization) localization->onOdometry(latest);
        for (auto* o : observers) o->onEstimate(t, latest);
      }

      if (ctl_tick.due(t_now)) {
        while (ctl_tick.due(t_now)) ctl_tick.advance();
        core::Twist cmd{t + sc.controller_timing.compute_latency_s, 0.0, 0.0};
        if (t_now >= start_delay) {
          const core::Pose2 control_pose = (localization && sc.localization.use_for_control)
                                               ? localization->mapToOdom().compose(latest.pose)
                                               : latest.pose;
          control::ControllerInput in{t, control_pose, latest.linear_x, latest.angular_z, last_cmd.linear_x,
                                      last_cmd.angular_z};
          const core::Twist c = nav ? nav->compute(t, latest, last_cmd) : controller->compute(in, ctl_dt);
          if (!std::isfinite(c.linear_x) || !std::isfinite(c.angular_z)) {
            throw ComponentError(fmt::format("controller produced a non-finite command at t = {:.3f} s", t));
          }
          cmd.linear_x = c.linear_x;
          cmd.angular_z = c.angular_z;
          if (!nav && controller->finished() && !finished) {
            finished = true;
            finished_at = t_now;
          }
        }
        sim.publish(cmd);
        for (auto* o : observers) o->onCommand(cmd);
        estimator->onCommand(cmd);
        last_cmd = cmd;
        if (t_now >= start_delay && !finished) commands.push_back({t, cmd.linear_x, cmd.angular_z});
      }

      if (sample_tick.due(t_now)) {
        while (sample_tick.due(t_now)) sample_tick.advance();
        if (!finished) {
          const core::GroundTruth gt = sim.truth();
          Sample s;
          s.t = t;
          s.truth = gt.pose;
          s.truth_q = gt.orientation;
          s.estimate = estimator->estimate(t).pose;
          if (localization) {
            s.estimate = localization->mapToOdom().compose(s.estimate);
            loc_samples.push_back({t, s.truth, s.estimate});
          }
          s.cmd_v = last_cmd.linear_x;
          s.cmd_omega = last_cmd.angular_z;
          const mjData* d = sim.data();
          s.saturated = std::abs(d->ctrl[0]) >= 0.999 * max_torque || std::abs(d->ctrl[1]) >= 0.999 * max_torque;
          s.obstacle_contacts = sim.obstacleContacts();
          samples.push_back(s);
          if (nav) nav->observe(t, gt.pose, s.obstacle_contacts);
        }
      }
      if (!observers.empty()) {
        StackView view;
        view.estimate = &latest;
        view.command = &last_cmd;
        view.last_scan = have_scan ? &last_scan : nullptr;
        if (!nav) view.lookahead = controller->debug().lookahead;
        for (auto* o : observers) o->onStep(sim, view);
      }
      // Once the path is done, let the car stop and end the run.
      if (finished && t_now - finished_at > core::kNanosPerSecond / 2) break;
      if (nav && nav->finished()) break;
      if (progress && t >= next_progress) {
        progress(t, sc.duration_s);
        next_progress += 1.0;
      }
    }
    if (localization) localization->finish();
    const auto& driver = sim.driver();
    dropped_fraction = driver.published() > 0 ? static_cast<double>(driver.dropped()) / driver.published() : 0.0;
    command_age = driver.meanCommandAge();
  } catch (const core::ConfigError&) {
    throw;  // bad input is not a failed run: the caller reports it with exit code 2
  } catch (const core::SimulationError& e) {
    result.status = "failed";
    result.reason = e.what();
  } catch (const ComponentError& e) {
    result.status = "failed";
    result.reason = e.what();
  } catch (const std::exception& e) {
    result.status = "failed";
    result.reason = fmt::format("a component threw at t = {:.3f} s: {}", core::toSeconds(t_now), e.what());
  }
  result.sim_time_s = core::toSeconds(t_now);
  result.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();

  std::vector<SampleErrors> errors;
  result.metrics = computeMetrics(result.path, samples, commands, sc.scoring, &errors);
  result.metrics["cmd_dropped_fraction"] = dropped_fraction;
  result.metrics["cmd_age_mean_s"] = command_age;
  if (localization) {
    for (const auto& [k, v] : slam::localizationMetrics(*localization, loc_samples, truth_map.get())) result.metrics[k] = v;
  }
  if (nav) {
    nav->addMetrics(core::toSeconds(t_now), &result.metrics);
    result.outcome = nav->outcome();
    result.outcome_reason = nav->reason();
  }
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const auto& s = samples[i];
    const auto& e = errors[i];
    result.trajectory.push_back({s.t, s.truth, s.estimate, e.reference, s.cmd_v, s.cmd_omega, e.lateral, e.yaw});
  }
  result.criteria = evaluateCriteria(sc.criteria, result.metrics, result.status == "ok");
  result.pass = result.status == "ok";
  for (const auto& c : result.criteria) result.pass = result.pass && c.pass;
  for (auto* o : observers) o->onFinish(result);
  return result;
}

}  // namespace carbench::scenario
