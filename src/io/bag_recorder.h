// Records a closed-loop run as a ROS 1 bag with the topic names and types the field uses:
//   /cmd_vel (geometry_msgs/Twist)          every command, at its publication time
//   /scan (sensor_msgs/LaserScan)           every scan, at its delivery time (stamp = measurement)
//   /imu/data (sensor_msgs/Imu)             gyro + accelerometer, no orientation
//   /jp61/imu (sensor_msgs/Imu)             the JP61 yaw as orientation only
//   /joint_states (sensor_msgs/JointState)  wheel angles and speeds (wheel_left_joint, wheel_right_joint)
//   /wheel_odom (nav_msgs/Odometry)         wheel odometry from the encoders, nominal geometry
//   /odometry/filtered (nav_msgs/Odometry)  every estimate the controller sees
//   /ground_truth/odom (nav_msgs/Odometry)  the true pose and body twist, on the scoring grid
//   /tf (tf2_msgs/TFMessage)                map -> odom -> base_link, on the scoring grid
//   /tf_static (tf2_msgs/TFMessage)         base_link -> laser, imu_link, jp61_link (latched)
//   /path (nav_msgs/Path)                   the reference, poses stamped with their reference time
//   /carbench/run_info (std_msgs/String)    JSON: scenario, seed, status, the scored window
// Bag time is simulated time. The recorder only watches: a run with it gives the same metrics
// as one without (tested). The file appears under its name only when the run has finished.
#pragma once

#include <map>
#include <memory>
#include <string>

#include "core/time.h"
#include "estimation/wheel_odometry.h"
#include "io/ros_bag.h"
#include "scenario/run_observer.h"

namespace carbench::io {

// Topic names, shared by the recorder, the scorer and the replay.
namespace topics {
inline constexpr const char* kCmdVel = "/cmd_vel";
inline constexpr const char* kScan = "/scan";
inline constexpr const char* kImu = "/imu/data";
inline constexpr const char* kJp61 = "/jp61/imu";
inline constexpr const char* kJointStates = "/joint_states";
inline constexpr const char* kWheelOdom = "/wheel_odom";
inline constexpr const char* kFiltered = "/odometry/filtered";
inline constexpr const char* kGroundTruth = "/ground_truth/odom";
inline constexpr const char* kTf = "/tf";
inline constexpr const char* kTfStatic = "/tf_static";
inline constexpr const char* kPath = "/path";
inline constexpr const char* kRunInfo = "/carbench/run_info";
}  // namespace topics

inline constexpr const char* kLeftWheelJoint = "wheel_left_joint";
inline constexpr const char* kRightWheelJoint = "wheel_right_joint";

class BagRecorder final : public scenario::RunObserver {
 public:
  // `path`: the bag to write (its folder must exist). Nothing is created before onStart.
  explicit BagRecorder(std::string path);
  ~BagRecorder() override;

  void onStart(const scenario::Scenario& scenario, const sim::Simulator& sim, const core::Path& path) override;
  void onStep(const sim::Simulator& sim, const scenario::StackView& stack) override;
  void onMessage(double t_delivered, const core::SensorMessage& message) override;
  void onEstimate(double t, const core::Odometry& estimate) override;
  void onCommand(const core::Twist& command) override;
  void onFinish(const scenario::RunResult& result) override;

  // Messages written per topic (complete after onFinish).
  const std::map<std::string, std::size_t>& counts() const { return counts_; }

 private:
  template <class R>
  void put(const char* topic, core::Nanos t, const R& record);

  std::string path_;
  std::unique_ptr<BagWriter> writer_;
  std::unique_ptr<estimation::WheelOdometry> wheel_odometry_;
  core::PeriodicSchedule before_start_, after_start_;
  core::Nanos start_delay_ = 0;
  double cmd_latency_s_ = 0.0;
  std::map<std::string, std::size_t> counts_;
};

// Conversions used by the recorder and the readers.
OdometryRecord toRecord(const core::Odometry& odometry);
Eigen::Quaterniond yawQuaternion(double yaw);
double yawOf(const Eigen::Quaterniond& q);

}  // namespace carbench::io
