// Odometry calibration from a bag: wheel angles from a sensor_msgs/JointState topic (the two
// drive joints by name) against a reference nav_msgs/Odometry topic (/ground_truth/odom in a
// simulated run; a scan-matching or pose-graph odometry topic on a real car).
#pragma once

#include <string>

#include "estimation/odometry_calibration.h"

namespace carbench::io {

struct BagCalibrationOptions {
  std::string bag;
  std::string joint_topic = "/joint_states";
  std::string reference_topic = "/ground_truth/odom";
  // If set, the reference motion is this TUM trajectory instead of reference_topic: e.g. the
  // scan-matched / pose-graph trajectory of `carbench slam BAG` on a real car's bag.
  std::string reference_tum;
  std::string left_joint = "wheel_left_joint";
  std::string right_joint = "wheel_right_joint";
  double nominal_radius_m = 0.0325;
  double nominal_track_m = 0.165;
  estimation::CalibrationOptions fit;
};

// Throws core::ConfigError naming the bag and the topic or joint when the data is unusable.
estimation::CalibrationResult calibrateFromBag(const BagCalibrationOptions& options);

}  // namespace carbench::io
