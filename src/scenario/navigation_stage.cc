#include "scenario/navigation_stage.h"

#include <cmath>
#include <filesystem>

#include <fmt/format.h>

#include "core/error.h"
#include "core/files.h"
#include "core/map_io.h"
#include "planning/trajectory.h"
#include "sim/simulator.h"
#include "sim/world_gen.h"
#include "sim/world_map.h"

namespace carbench::scenario {
namespace {

// The scorer's map: the ground truth resampled onto the navigator's cells (its extent holds the
// start and the goal); never sees a scan. The navigator's own static layer may be a map file or
// empty, so it is not the truth.
std::unique_ptr<planning::Costmap> scorerMap(const core::OccupancyGrid& truth, const planning::Costmap& navigator_map,
                                             const planning::NavigatorParams& nav) {
  const auto& g = navigator_map.grid();
  const std::vector<core::Pose2> corners{{g.origin.x, g.origin.y, 0.0},
                                         {g.origin.x + g.width * g.resolution, g.origin.y + g.height * g.resolution, 0.0}};
  const core::OccupancyGrid grid = planning::resampleAndExtend(truth, g.resolution, corners, 0.0);
  return std::make_unique<planning::Costmap>(grid, nav.footprint.inscribedRadius(), nav.costmap);
}

}  // namespace

NavigationStage::NavigationStage(const Scenario& sc, const planning::NavigatorParams& params, const sim::Simulator& sim)
    : sc_(sc), params_(params), start_time_(sc.controller_timing.start_delay_s) {
  const auto& nav = params_;
  const auto& world = sc.sim.world;
  if (sc.goal->from_world) {
    const auto g = sim::worldGoal(sim.model());
    if (!g) throw core::ConfigError(fmt::format("{}: goal = \"world\", but world {} defines no goal (a site named \"goal\")", sc.source, world.file));
    goal_ = *g;
  } else {
    goal_ = sc.goal->pose;
  }
  if (sim::isGeneratedWorld(world.file) && world.file.starts_with("barn:")) {
    reference_length_ = sim::generateWorld(world.file, world.generator, sc.source).reference_length_m;
  }
  sim::WorldMapParams map_params;
  map_params.resolution_m = nav.costmap.resolution_m;
  const core::OccupancyGrid truth = sim::worldOccupancyGrid(sim.model(), map_params);
  const core::Pose2 start{world.start_x_m, world.start_y_m, world.start_yaw_rad};
  const core::Pose2 laser = sim.lidarMount();
  if (nav.map_file.empty()) {
    navigator_ = std::make_unique<planning::Navigator>(nav, truth, start, goal_, laser);
  } else {
    // A given static map (SLAM, map_server) for planning; the scorer keeps the ground truth.
    std::filesystem::path file = nav.map_file;
    if (file.is_relative() && !core::pathExists(file)) file = std::filesystem::path(sc.source).parent_path() / file;
    if (!core::pathExists(file)) {
      throw core::ConfigError(fmt::format("{}: planner.map_file: {} does not exist", sc.source, nav.map_file));
    }
    navigator_ = std::make_unique<planning::Navigator>(nav, core::readMapYaml(file.string()), start, goal_, laser);
  }
  truth_map_ = scorerMap(truth, navigator_->costmap(), nav);
  if (navigator_->outcome() == planning::NavOutcome::kNoPath) {
    gaveUp(start_time_, planning::NavOutcome::kNoPath, navigator_->reason());
  } else {
    reference_ = navigator_->initialPath();
    planning::TrajectoryParams tp;
    tp.target_speed_mps = nav.dwa.max_v_mps;
    tp.max_accel_mps2 = nav.dwa.acc_v_mps2;
    tp.max_lateral_accel_mps2 = 5.0;
    tp.max_curvature = 100.0;
    planning::assignSpeedProfile(reference_, tp);
    if (reference_length_ <= 0.0) reference_length_ = reference_.length();
  }
}

core::Twist NavigationStage::compute(double t, const core::Odometry& estimate, const core::Twist& last_cmd) {
  if (finished()) return {t, 0.0, 0.0};
  const core::Twist c = navigator_->compute(t, estimate, last_cmd.linear_x, last_cmd.angular_z);
  const auto o = navigator_->outcome();
  if (o == planning::NavOutcome::kStuck || o == planning::NavOutcome::kNoPath) {
    gaveUp(t, o, navigator_->reason());
  }
  // kSuccess by the estimate is only the navigator's view: the truth decides in observe().
  return c;
}

void NavigationStage::gaveUp(double t, planning::NavOutcome why, const std::string& reason) {
  // The navigator stopped for good: the car stands until the time limit, so BARN's run.py would
  // report a timeout. The run ends now with that outcome; nav_stuck / nav_no_path say why.
  (why == planning::NavOutcome::kNoPath ? no_path_ : stuck_) = true;
  outcome_ = planning::NavOutcome::kTimeout;
  reason_ = fmt::format("timeout: the navigator gave up at t = {:.2f} s: {}", t, reason);
  end_time_ = timeLimitEnd();
}

double NavigationStage::timeLimitEnd() const {
  if (params_.time_limit_s > 0.0) return clockStart() + params_.time_limit_s;
  return sc_.duration_s;
}

double NavigationStage::clockStart() const { return clock_start_ >= 0.0 ? clock_start_ : start_time_; }

void NavigationStage::startClock(double t, const core::Pose2& truth) {
  if (clock_start_ >= 0.0 || t < start_time_) return;
  const auto& w = sc_.sim.world;
  if (std::hypot(truth.x - w.start_x_m, truth.y - w.start_y_m) >= params_.clock_start_m) clock_start_ = t;
}

void NavigationStage::observe(double t, const core::Pose2& truth, int obstacle_contacts) {
  if (finished()) return;
  startClock(t, truth);
  if (have_last_) path_length_ += std::hypot(truth.x - last_.x, truth.y - last_.y);
  last_ = truth;
  have_last_ = true;
  planning::FootprintParams bare = params_.footprint;
  bare.safety_margin_m = 0.0;
  min_clearance_ = std::min(min_clearance_, std::max(0.0, planning::footprintClearance(*truth_map_, bare, truth, 1.0)));
  if (params_.time_limit_s > 0.0 && clock_start_ >= 0.0 && t - clock_start_ >= params_.time_limit_s) {
    outcome_ = planning::NavOutcome::kTimeout;
    reason_ = fmt::format("the goal was not reached within time_limit_s = {:.1f} s of the clock's start", params_.time_limit_s);
    end_time_ = timeLimitEnd();
    return;
  }
  if (obstacle_contacts > 0) {
    outcome_ = planning::NavOutcome::kCollision;
    reason_ = fmt::format("collision at ({:.2f}, {:.2f}) at t = {:.2f} s", truth.x, truth.y, t);
    end_time_ = t;
    min_clearance_ = 0.0;
    return;
  }
  const auto& gc = params_.goal_checker;
  const double d = std::hypot(goal_.x - truth.x, goal_.y - truth.y);
  const bool yaw_ok = gc.yaw_tolerance_rad >= core::kPi || std::abs(core::angleDiff(goal_.yaw, truth.yaw)) <= gc.yaw_tolerance_rad;
  if (d <= gc.xy_tolerance_m && yaw_ok) {
    outcome_ = planning::NavOutcome::kSuccess;
    end_time_ = t;
    return;
  }
  if (navigator_->outcome() == planning::NavOutcome::kSuccess) {
    // The navigator stopped on its estimate while the truth is elsewhere: it will not move again.
    gaveUp(t, planning::NavOutcome::kStuck,
           fmt::format("it reached the goal by its estimate, but the car is {:.2f} m from it", d));
  }
}

void NavigationStage::addMetrics(double t_end, MetricMap* m) {
  if (!finished()) {
    outcome_ = planning::NavOutcome::kTimeout;
    reason_ = fmt::format("the goal was not reached within {:.1f} s", sc_.duration_s);
    end_time_ = t_end;
  }
  using planning::NavOutcome;
  const double time = std::max(0.0, end_time_ - clockStart());
  const bool success = outcome_ == NavOutcome::kSuccess;
  (*m)["nav_success"] = success ? 1.0 : 0.0;
  (*m)["nav_collision"] = outcome_ == NavOutcome::kCollision ? 1.0 : 0.0;
  (*m)["nav_timeout"] = outcome_ == NavOutcome::kTimeout ? 1.0 : 0.0;
  (*m)["nav_stuck"] = stuck_ ? 1.0 : 0.0;
  (*m)["nav_no_path"] = no_path_ ? 1.0 : 0.0;
  (*m)["nav_recoveries"] = navigator_->debug().progress_recoveries;
  (*m)["nav_time_s"] = time;
  (*m)["nav_reference_length_m"] = reference_length_;
  (*m)["nav_score_2ot"] = planning::barnScore(success, time, reference_length_, 2.0);
  (*m)["nav_score_4ot"] = planning::barnScore(success, time, reference_length_, 4.0);
  (*m)["path_length_m"] = path_length_;
  (*m)["min_clearance_m"] = have_last_ ? min_clearance_ : 0.0;
}

}  // namespace carbench::scenario
