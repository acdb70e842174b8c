// Trajectories in the TUM RGB-D format that the evo tool reads: one pose per line,
// "timestamp tx ty tz qx qy qz qw" (seconds, metres, quaternion), space separated. The one
// writer of the format: trajectory export (src/io) and the SLAM trajectory (src/slam) use it.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace carbench::core {

// One pose of a trajectory: its time, position and orientation.
struct TumPose {
  double t = 0.0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
};

// How formatTum writes the numbers: fixed-point with these many decimals.
struct TumFormat {
  int decimals = 9;           // of the time stamp and the position
  int rotation_decimals = 9;  // of the quaternion
  bool header = false;        // a first line "# t x y z qx qy qz qw"
  bool planar = false;        // z, qx and qy written as a bare 0: a trajectory in the plane
};

// The lines of `poses`, one per pose; the orientation is written as given (pass unit quaternions).
std::string formatTum(const std::vector<TumPose>& poses, const TumFormat& format = {});

}  // namespace carbench::core
