// Trajectories in the TUM RGB-D format that the evo tool reads: one pose per line,
// "timestamp tx ty tz qx qy qz qw" (seconds, metres, unit quaternion), space separated.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "scenario/runner.h"

namespace carbench::io {

struct TumPose {
  double t = 0.0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
};

std::string tumText(const std::vector<TumPose>& poses);
// Writes through a temporary file renamed into place.
void writeTum(const std::string& file, const std::vector<TumPose>& poses);
// Every pose of a nav_msgs/Odometry topic, stamped with the message header stamp.
std::vector<TumPose> tumFromBag(const std::string& bag, const std::string& topic);
// The truth (estimate = false) or the estimate of a scored run's trajectory rows.
std::vector<TumPose> tumFromTrajectory(const std::vector<scenario::TrajectoryRow>& rows, bool estimate);

}  // namespace carbench::io
