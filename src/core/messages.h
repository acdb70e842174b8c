// Messages between the simulator and the robot stack. They mirror the ROS messages a user
// knows (field names follow sensor_msgs / nav_msgs / geometry_msgs), with stamps in seconds of
// simulated time, SI units and REP-103 axes (x forward, y left, z up), REP-105 frames.
// `stamp` is always the time of measurement, never the time of delivery.
#pragma once

#include <array>
#include <cstdint>
#include <variant>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "core/se2.h"

namespace carbench::core {

enum class Frame : std::uint8_t { kMap, kOdom, kBaseLink, kLaser, kImu, kJp61 };

inline const char* frameName(Frame f) {
  switch (f) {
    case Frame::kMap: return "map";
    case Frame::kOdom: return "odom";
    case Frame::kBaseLink: return "base_link";
    case Frame::kLaser: return "laser";
    case Frame::kImu: return "imu_link";
    case Frame::kJp61: return "jp61_link";
  }
  return "unknown";
}

// geometry_msgs/Twist as a velocity command; `stamp` is the time it was published.
struct Twist {
  double stamp = 0.0;
  double linear_x = 0.0;   // m/s
  double angular_z = 0.0;  // rad/s
};

// sensor_msgs/LaserScan. Beam i was measured at stamp + i * time_increment at angle
// angle_min + i * angle_increment in the laser frame. REP-117 values: +inf no return within
// range_max, -inf closer than range_min, NaN a dropped (invalid) measurement.
struct LaserScan {
  double stamp = 0.0;
  Frame frame = Frame::kLaser;
  double angle_min = 0.0;
  double angle_max = 0.0;
  double angle_increment = 0.0;
  double time_increment = 0.0;
  double scan_time = 0.0;
  double range_min = 0.0;
  double range_max = 0.0;
  std::vector<float> ranges;
};

// sensor_msgs/Imu without orientation (orientation_covariance[0] = -1 in ROS terms).
struct Imu {
  double stamp = 0.0;
  Frame frame = Frame::kImu;
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();     // rad/s, sensor frame
  Eigen::Vector3d linear_acceleration = Eigen::Vector3d::Zero();  // m/s^2, specific force
  double angular_velocity_variance = 0.0;                         // (rad/s)^2, per axis
  double linear_acceleration_variance = 0.0;                      // (m/s^2)^2, per axis
};

// The JP61's one output: the accumulated yaw angle, as the part reports it (not wrapped, with
// its power-up zero-point offset). In ROS it travels as sensor_msgs/Imu with orientation only.
struct YawAngle {
  double stamp = 0.0;
  Frame frame = Frame::kJp61;
  double yaw = 0.0;           // rad, accumulated
  double yaw_variance = 0.0;  // rad^2
};

// Wheel encoders, like sensor_msgs/JointState for the joints {left, right}.
struct WheelEncoders {
  double stamp = 0.0;
  std::array<std::int64_t, 2> ticks{};   // raw counts, left and right
  std::array<double, 2> position{};      // rad, ticks converted with ticks_per_rev
  std::array<double, 2> velocity{};      // rad/s, tick difference over the sample period
  int ticks_per_rev = 0;
};

// nav_msgs/Odometry in the plane: pose in `frame`, twist in `child_frame`.
struct Odometry {
  double stamp = 0.0;
  Frame frame = Frame::kOdom;
  Frame child_frame = Frame::kBaseLink;
  Pose2 pose;
  double linear_x = 0.0;
  double linear_y = 0.0;
  double angular_z = 0.0;
  Eigen::Matrix3d pose_covariance = Eigen::Matrix3d::Zero();   // x, y, yaw
  Eigen::Matrix3d twist_covariance = Eigen::Matrix3d::Zero();  // vx, vy, wz
};

// The true state, for scoring only: the robot stack never receives it.
struct GroundTruth {
  double stamp = 0.0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // m, world
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  Pose2 pose;                                                 // planar projection
  Eigen::Vector3d linear_velocity = Eigen::Vector3d::Zero();   // m/s, base_link frame
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();  // rad/s, base_link frame
  std::array<double, 2> wheel_speed{};                         // rad/s, left and right
};

using SensorMessage = std::variant<LaserScan, Imu, YawAngle, WheelEncoders, GroundTruth>;

}  // namespace carbench::core
