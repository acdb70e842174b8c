// The goal mode of the runner: builds the ground-truth map of the world (the costmap's static
// layer), the navigator, and judges the run from the truth as BARN's run.py does. The clock
// starts when the car has moved planner.clock_start_m from its start; the outcome is one of
// success (the car within the goal tolerance), collision (any contact with an obstacle ends the
// run) and timeout (planner.time_limit_s after the clock's start, or the end of the run). A
// navigator that gives up (stuck after its recoveries, no path) leaves the car standing until
// the limit: the run ends at once as a timeout, with nav_stuck or nav_no_path saying why.
// Adds the nav_* metrics.
#pragma once

#include <memory>
#include <string>

#include "core/messages.h"
#include "core/path.h"
#include "planning/costmap.h"
#include "planning/navigator.h"
#include "scenario/metrics.h"
#include "scenario/scenario.h"

namespace carbench::sim {
class Simulator;
}

namespace carbench::scenario {

class NavigationStage {
 public:
  // Throws core::ConfigError when the goal comes from a world that defines none.
  NavigationStage(const Scenario& scenario, const planning::NavigatorParams& params, const sim::Simulator& sim);

  // The initial global plan with a speed profile: the reference path for metrics and
  // observers (empty when there is no path).
  const core::Path& referencePath() const { return reference_; }
  void onScan(const core::LaserScan& scan) { navigator_->onScan(scan); }
  core::Twist compute(double t, const core::Odometry& estimate, const core::Twist& last_cmd);
  // At every scoring sample: judges success and collision from the truth.
  void observe(double t, const core::Pose2& truth, int obstacle_contacts);
  // True once the run has an outcome (the runner stops).
  bool finished() const { return outcome_ != planning::NavOutcome::kNone; }
  // Fills the nav_* metrics; a run without an outcome at `t_end` timed out.
  void addMetrics(double t_end, MetricMap* metrics);
  planning::NavOutcome outcome() const { return outcome_; }
  const std::string& reason() const { return reason_; }
  const planning::Navigator& navigator() const { return *navigator_; }
  const core::Pose2& goal() const { return goal_; }

 private:
  void gaveUp(double t, planning::NavOutcome why, const std::string& reason);
  void startClock(double t, const core::Pose2& truth);
  double clockStart() const;    // the clock's start, or the start delay before it started
  double timeLimitEnd() const;  // when the run times out
  const Scenario& sc_;
  planning::NavigatorParams params_;
  core::Pose2 goal_;
  double start_time_;
  double reference_length_ = 0.0;
  std::unique_ptr<planning::Navigator> navigator_;
  std::unique_ptr<planning::Costmap> truth_map_;
  core::Path reference_;
  planning::NavOutcome outcome_ = planning::NavOutcome::kNone;
  std::string reason_;
  double end_time_ = -1.0;
  double path_length_ = 0.0, min_clearance_ = 1e9;
  bool have_last_ = false;
  core::Pose2 last_;
  double clock_start_ = -1.0;
  bool stuck_ = false, no_path_ = false;
};

}  // namespace carbench::scenario
