// Replay: the recorded sensor topics of a bag fed to an estimator offline, on the same
// multi-rate schedule as the closed loop (messages are handed over at their bag (delivery) time,
// the estimator runs at its rate and publishes at its latency), so a carbench bag replayed with
// its own scenario reproduces the recorded /odometry/filtered.
//   /joint_states -> WheelEncoders (ticks = angle * ticks_per_rev / 2 pi, rounded)
//   /imu/data     -> Imu
//   /jp61/imu     -> YawAngle (the orientation's yaw, unwrapped into an accumulated angle)
//   /scan         -> LaserScan
//   /cmd_vel      -> Estimator::onCommand at its control tick (bag time - command latency)
// SLAM back ends replay the same way once they exist (they take the same messages).
#pragma once

#include <string>
#include <vector>

#include "core/messages.h"
#include "scenario/scenario.h"

namespace carbench::io {

struct ReplayOptions {
  std::string bag;
  std::string joint_topic = "/joint_states", imu_topic = "/imu/data", jp61_topic = "/jp61/imu", scan_topic = "/scan";
  std::string cmd_topic = "/cmd_vel";
  std::string left_joint = "wheel_left_joint", right_joint = "wheel_right_joint";
};

struct ReplayResult {
  std::vector<core::Odometry> estimates;  // in publication order
  std::size_t messages = 0;               // sensor messages fed
};

// `sc` supplies the estimator (type and parameters), its timing, the nominal geometry, the
// encoder resolution and the start pose. Throws core::ConfigError naming bag and topic.
ReplayResult replayBag(const scenario::Scenario& sc, const ReplayOptions& options);

}  // namespace carbench::io
