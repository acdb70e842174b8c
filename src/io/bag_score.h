// Scoring a recorded bag with the same metrics as a simulated run (scenario/metrics.h): the
// "truth" is the ground-truth topic when the bag has one (a simulated run, or a real car with
// motion capture), otherwise the odometry topic itself (then the est_* metrics are 0); the
// estimate is the localization pose topic when the bag has one (/amcl_pose, /slam_pose: the
// map-frame pose a SLAM / AMCL run scores; with /amcl_pose and a recorded AMCL configuration the
// amcl_* metrics too), else the odometry topic; the commands are the command topic. The
// reference path comes from a CSV file (x,y[,yaw] per row, a header row allowed) or a scenario
// file (its path, shifted by its start delay) given as `path`; without one from the scenario the
// bag recorded (run_info "config", a carbench bag of a path-following run: the run's own dense
// path, scoring and criteria), else from the bag's nav_msgs/Path topic.
//
// The scored window: --start/--end when given; else the window the run recorded in
// /carbench/run_info (bags written by carbench); else from the path's first stamp to the first
// zero command after the car was commanded to move (the controller stops at the path's end).
// Metrics a bag cannot show (collisions, saturation_fraction, cmd_dropped_fraction,
// cmd_age_mean_s) are left out.
#pragma once

#include <limits>
#include <string>

#include "core/path.h"
#include "scenario/runner.h"
#include "scenario/scenario.h"

namespace carbench::io {

struct BagScoreOptions {
  std::string bag;
  std::string path;                      // "" : the bag's scenario, else its path topic; else a .csv or a scenario .json
  std::string odom_topic = "/odometry/filtered";
  // geometry_msgs/PoseWithCovarianceStamped, the estimate when present: "auto" (/amcl_pose, else
  // /slam_pose, when in the bag), "none" (always the odometry topic) or a topic name.
  std::string pose_topic = "auto";
  std::string cmd_topic = "/cmd_vel";
  std::string truth_topic = "/ground_truth/odom";
  // The path topic when `path` is "": "" (the recorded scenario's path when the bag has one,
  // else /path) or a nav_msgs/Path topic.
  std::string path_topic;
  double start_s = std::numeric_limits<double>::quiet_NaN();
  double end_s = std::numeric_limits<double>::quiet_NaN();
  // Publication delay of the commands after the control tick (shifts /cmd_vel back in time);
  // NaN: from run_info, else 0.
  double cmd_latency_s = std::numeric_limits<double>::quiet_NaN();
};

struct BagScore {
  scenario::Scenario scenario;  // name, scoring params, criteria; `resolved` describes the inputs
  scenario::RunResult result;
  bool truth_from_odometry = false;  // the bag had no ground-truth topic
};

// Throws core::ConfigError naming the file and the topic or option when the input is unusable.
BagScore scoreBag(const BagScoreOptions& options);

// A reference path from a nav_msgs/Path record's poses or from plain points: arc length,
// curvature (central differences of the heading) and speed are recomputed.
core::Path pathFromPoints(const std::vector<std::array<double, 4>>& xy_yaw_t);
core::Path readPathCsv(const std::string& file);

}  // namespace carbench::io
