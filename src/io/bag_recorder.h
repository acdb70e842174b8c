// Records a closed-loop run as a ROS 1 bag with the topic names and types the field uses (the
// list in namespace topics below). Bag time is simulated time. The recorder only watches: a run
// with it gives the same metrics as one without (tested). The file appears under its name only
// when the run has finished.
#pragma once

#include <map>
#include <memory>
#include <string>

#include "core/params.h"
#include "core/time.h"
#include "estimation/wheel_odometry.h"
#include "io/ros_bag.h"
#include "scenario/run_observer.h"

namespace carbench::io {

// The topics of a carbench bag, shared by the recorder, the scorer and the replay; after each
// name its ROS type and what the recorder writes there.
namespace topics {
// geometry_msgs/Twist: every command, at its publication time.
inline constexpr const char* kCmdVel = "/cmd_vel";
// sensor_msgs/LaserScan: every scan, at its delivery time (stamp = measurement).
inline constexpr const char* kScan = "/scan";
// sensor_msgs/Imu: gyro + accelerometer, no orientation.
inline constexpr const char* kImu = "/imu/data";
// sensor_msgs/Imu: the JP61 yaw as orientation only.
inline constexpr const char* kJp61 = "/jp61/imu";
// sensor_msgs/JointState: wheel angles and speeds (kLeftWheelJoint, kRightWheelJoint).
inline constexpr const char* kJointStates = "/joint_states";
// nav_msgs/Odometry: wheel odometry from the encoders, nominal geometry.
inline constexpr const char* kWheelOdom = "/wheel_odom";
// nav_msgs/Odometry: every estimate the controller sees.
inline constexpr const char* kFiltered = "/odometry/filtered";
// nav_msgs/Odometry: the true pose and body twist, on the scoring grid.
inline constexpr const char* kGroundTruth = "/ground_truth/odom";
// tf2_msgs/TFMessage: map -> odom -> base_link, on the scoring grid.
inline constexpr const char* kTf = "/tf";
// tf2_msgs/TFMessage: base_link -> laser, imu_link, jp61_link (latched).
inline constexpr const char* kTfStatic = "/tf_static";
// nav_msgs/Path: the reference, poses stamped with their reference time.
inline constexpr const char* kPath = "/path";
// std_msgs/String: JSON with the scenario, seed, status and the scored window.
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
core::Pose2 planarPose(const OdometryRecord& odometry);  // x, y and yawOf(orientation)

// Throws core::ConfigError unless `info` (bagTopics of `bag`) has `topic` with ROS type `type`;
// the message names `option`, the command-line option that chose the topic, when given.
void requireTopic(const std::map<std::string, TopicInfo>& info, const std::string& bag, const std::string& topic,
                  const char* type, const char* option = nullptr);

// The JSON object of the bag's last /carbench/run_info message; null when the bag has none or
// it does not hold an object.
core::Json runInfo(const std::map<std::string, TopicInfo>& info, const std::string& bag);

}  // namespace carbench::io
