// The navigation stack of a goal scenario: costmap (static map + live scan), A* global planner
// with replanning, DWA local planner with recovery (rotate in place, back up), a goal checker
// and a progress checker. The runner calls compute() at the control rate with the latest
// estimate; scans go in through onScan(). MuJoCo-free.
//
// Outcome codes (NavOutcome): success, collision, timeout, stuck, no_path. The navigator
// itself decides success (goal checker on the estimate), stuck (it gave up: the progress
// checker failed again after max_recoveries recoveries) and no_path (no plan at the start, or
// none for no_path_timeout_s); collision and timeout are decided by whoever owns the truth and
// the clock (the runner, which reports a navigator that gave up as BARN would: a timeout).
//
// Recovery, as move_base and Nav2 do it: when the progress checker fails, the navigator clears
// the scan obstacles around the robot, spins a full turn on the spot to see them again (or, when
// the footprint cannot turn, backs up), and replans at once. DWA finding no admissible arc is
// handled on the spot (rotate towards the path, else back up).
#pragma once

#include <deque>
#include <memory>
#include <optional>
#include <string>

#include "core/messages.h"
#include "core/occupancy_grid.h"
#include "core/params.h"
#include "planning/costmap.h"
#include "planning/dwa.h"
#include "planning/global_planner.h"

namespace carbench::planning {

enum class NavOutcome { kNone, kSuccess, kCollision, kTimeout, kStuck, kNoPath };
const char* navOutcomeName(NavOutcome o);  // "", "success", "collision", "timeout", "stuck", "no_path"

struct GoalCheckerParams {
  double xy_tolerance_m = 0.25;
  double yaw_tolerance_rad = 3.1416;

  template <class V>
  void visit(V& v) {
    v.num("xy_tolerance_m", xy_tolerance_m, {.unit = "m", .min = 0.01, .max = 10, .doc = "a run succeeds when the car (truth) is this close to the goal; the navigator itself stops within half of it by its estimate"});
    v.num("yaw_tolerance_rad", yaw_tolerance_rad, {.unit = "rad", .min = 0.001, .max = 3.1416, .doc = "and within this yaw of the goal's yaw (3.1416: any yaw)"});
  }
};

struct ProgressCheckerParams {
  double required_movement_m = 0.3;
  double time_allowance_s = 10.0;
  int max_recoveries = 3;

  template <class V>
  void visit(V& v) {
    v.num("required_movement_m", required_movement_m, {.unit = "m", .min = 0.01, .max = 10, .doc = "the robot must move this far ..."});
    v.num("time_allowance_s", time_allowance_s, {.unit = "s", .min = 0.5, .max = 3600, .doc = "... within this time, or the recovery behaviour runs"});
    v.integer("max_recoveries", max_recoveries, {.min = 0, .max = 100, .doc = "after this many recoveries in a row without progress the navigator gives up (outcome timeout, nav_stuck 1)"});
  }
};

struct RecoveryParams {
  double rotate_omega_radps = 1.0;
  double backup_v_mps = -0.15;
  double backup_distance_m = 0.15;
  double clear_radius_m = 3.0;
  double spin_rad = 6.2832;
  double timeout_s = 10.0;

  template <class V>
  void visit(V& v) {
    v.num("rotate_omega_radps", rotate_omega_radps, {.unit = "rad/s", .min = 0.05, .max = 10, .doc = "yaw rate of the rotate-in-place and spin recoveries"});
    v.num("backup_v_mps", backup_v_mps, {.unit = "m/s", .min = -2, .max = -0.01, .doc = "speed of the back-up recovery"});
    v.num("backup_distance_m", backup_distance_m, {.unit = "m", .min = 0.01, .max = 2, .doc = "free space required behind the robot to back up, and how far the progress recovery backs up"});
    v.num("clear_radius_m", clear_radius_m, {.unit = "m", .min = 0, .max = 100, .doc = "progress recovery: scan obstacles within this distance of the robot are forgotten (the spin sees them again); 0: none"});
    v.num("spin_rad", spin_rad, {.unit = "rad", .min = 0, .max = 12.57, .doc = "progress recovery: how far to spin on the spot (0: back up instead)"});
    v.num("timeout_s", timeout_s, {.unit = "s", .min = 0.5, .max = 600, .doc = "a progress recovery ends after this long even if its spin or back-up is not done"});
  }
};

struct NavigatorParams {
  FootprintParams footprint;
  CostmapParams costmap;
  GlobalPlannerParams global;
  DwaParams dwa;
  GoalCheckerParams goal_checker;
  ProgressCheckerParams progress_checker;
  RecoveryParams recovery;
  double replan_period_s = 1.0;
  double blocked_horizon_m = 3.0;
  double no_path_timeout_s = 5.0;
  double map_margin_m = 1.0;
  double max_map_growth_m = 20.0;
  double clock_start_m = 0.1;
  double time_limit_s = 0.0;
  std::string map_file;
  bool use_static_map = true;

  template <class V>
  void visit(V& v) {
    v.flag("use_static_map", use_static_map, "plan on the static map (map_file, or the world's ground truth); false: start from an empty map of the same extent and build it from the lidar alone (needs costmap.use_scan and costmap.scan_memory true), as BARN's move_base baseline does");
    v.text("map_file", map_file, "the static map as a map_server YAML (a SLAM map, a ROS map), relative to the scenario file; empty: the world's ground-truth map. Scoring always uses the ground truth");
    v.section("footprint", footprint);
    v.section("costmap", costmap);
    v.section("global", global);
    v.section("dwa", dwa);
    v.section("goal_checker", goal_checker);
    v.section("progress_checker", progress_checker);
    v.section("recovery", recovery);
    v.num("replan_period_s", replan_period_s, {.unit = "s", .min = 0.05, .max = 3600, .doc = "the global path is replanned this often (and at once when it becomes blocked)"});
    v.num("blocked_horizon_m", blocked_horizon_m, {.unit = "m", .min = 0.1, .max = 100, .doc = "the path counts as blocked when an obstacle is on it within this length ahead"});
    v.num("no_path_timeout_s", no_path_timeout_s, {.unit = "s", .min = 0, .max = 3600, .doc = "outcome no_path when replanning keeps failing this long"});
    v.num("map_margin_m", map_margin_m, {.unit = "m", .min = 0, .max = 100, .doc = "the map is grown with free cells so start and goal lie at least this far inside"});
    v.num("max_map_growth_m", max_map_growth_m, {.unit = "m", .min = 0, .max = 1000, .doc = "a start or goal farther than this outside the map is outcome no_path (goal outside the map)"});
    v.num("clock_start_m", clock_start_m, {.unit = "m", .min = 0, .max = 10, .doc = "the run's clock (nav_time_s, time_limit_s) starts when the car (truth) is this far from its start, as BARN's run.py starts it; 0: at the end of the controller's start delay"});
    v.num("time_limit_s", time_limit_s, {.unit = "s", .min = 0, .max = 86400, .doc = "outcome timeout when the goal is not reached this long after the clock starts (BARN: 100 s); 0: the run's duration_s is the limit"});
  }
  // Without a prior map the lidar is the only source of obstacles, and what it saw must stay.
  void validate(const core::ParamCheck& check) const {
    if (use_static_map) return;
    check.require(costmap.use_scan, "costmap.use_scan", "must be true when use_static_map is false (the lidar is then the only source of obstacles)");
    check.require(costmap.scan_memory, "costmap.scan_memory", "must be true when use_static_map is false (obstacles out of the lidar's view would be forgotten)");
  }
};

struct NavDebug {
  DwaResult dwa;
  int replans = 0;
  int failed_replans = 0;
  int recoveries = 0;
  int progress_recoveries = 0;
  std::string mode;  // "dwa", "rotate", "backup", "stop", "goal_yaw", "spin", "recover_backup", "done"
};

class Navigator {
 public:
  // `static_map`: the map frame equals the odom frame the estimates are in. `laser_mount` is
  // the laser's pose on base_link.
  Navigator(const NavigatorParams& params, const core::OccupancyGrid& static_map, const core::Pose2& start,
            const core::Pose2& goal, const core::Pose2& laser_mount);

  // The scan is used at the next compute(), each beam placed with the pose at its own time.
  void onScan(const core::LaserScan& scan);
  // One control cycle: returns (v, omega). `cmd_v`, `cmd_omega`: the last command published.
  core::Twist compute(double t, const core::Odometry& estimate, double cmd_v, double cmd_omega);

  NavOutcome outcome() const { return outcome_; }
  const std::string& reason() const { return reason_; }
  const core::Path& globalPath() const { return path_; }
  const core::Path& initialPath() const { return initial_path_; }
  const Costmap& costmap() const { return *costmap_; }
  const NavDebug& debug() const { return debug_; }
  const NavigatorParams& params() const { return params_; }

 private:
  bool replan(const core::Pose2& from, double t);
  void integrateScan();
  // Progress checker: false when it failed for the last time (the navigator gave up).
  bool checkProgress(double t, const core::Pose2& pose, double to_goal);
  // One cycle of the running progress recovery; false once it is done.
  bool progressRecovery(double t, const core::Pose2& pose, core::Twist* cmd);
  // DWA found no admissible arc: rotate towards the path, back up, or stop.
  void localRecovery(const core::Pose2& pose, core::Twist* cmd);
  core::Pose2 poseAt(double t) const;
  bool footprintFree(const core::Pose2& pose) const;
  // Yaw from the robot's heading to the path 0.5 m ahead (rad, positive: turn left).
  double headingErrorToPath(const core::Pose2& pose) const;
  // The pose backup_distance_m straight behind.
  core::Pose2 behind(const core::Pose2& pose) const;

  NavigatorParams params_;
  core::Pose2 goal_, laser_mount_;
  std::unique_ptr<Costmap> costmap_;
  GlobalPlanner global_;
  DwaPlanner dwa_;
  core::Path path_, initial_path_;
  std::size_t hint_ = 0;
  double last_plan_t_ = -1e9, plan_fail_since_ = -1.0;
  std::deque<std::pair<double, core::Pose2>> history_;
  std::optional<core::LaserScan> pending_scan_;
  double anchor_t_ = -1.0;
  core::Pose2 anchor_;
  // The progress recovery: failures in a row, and the running behaviour's state.
  struct Recovery {
    bool active = false, backing = false;
    double until_t = 0.0, spin_left = 0.0, last_yaw = 0.0, sign = 1.0;
    core::Pose2 from;
  };
  int failures_ = 0;
  double failed_at_to_goal_ = 1e18;  // distance to the goal at the last failure
  Recovery recovery_;
  NavOutcome outcome_ = NavOutcome::kNone;
  std::string reason_;
  NavDebug debug_;
};

// The BARN benchmark's score of one run: success * OT / clip(time, floor_ot * OT, 8 OT), with
// OT = reference_length_m / 2 (the optimal time at 2 m/s). 0 for a failed run. BARN's run.py
// uses floor_ot = 2 (at most 0.5); the published move_base baselines (DWA 0.1693) and the 2022
// learning methods were scored with floor_ot = 4 (at most 0.25).
double barnScore(bool success, double time_s, double reference_length_m, double floor_ot);

}  // namespace carbench::planning
