// Records a closed-loop run as a ROS 1 bag with the topic names and types the field uses (the
// list in namespace topics below), frames as REP-105 has them (map -> odom -> base_link). Bag
// time is simulated time. The recorder only watches: a run with it gives the same metrics as one
// without (tested). The file appears under its name only when the run has finished.
//
// Stamps: simulated seconds, the run starting at t = 0, which ROS reads as "no time" (tf2 takes
// a stamp 0 for "the latest", rosbag refuses a bag time 0). A header stamp 0.0 is therefore
// only on the sensor samples really measured at t = 0 (the first IMU, encoder and JP61 samples,
// the first scan's sweep start); what the recorder stamps itself (truth, /tf, /tf_static, /path,
// the localization pose, /map, /clock) is stamped with the instant it is written, the first
// physics step at the earliest.
//
// Covariances (x y z roll pitch yaw; z, roll and pitch get 1e6 as two_d_mode publishers do):
// /wheel_odom's pose covariance is estimation::WheelOdometry's model with the scenario's
// estimator.wheel_variance_per_m (each wheel's travel d adds variance wheel_variance_per_m * |d|,
// propagated through the arcs: it grows with distance) plus the encoders' resolution (where a
// wheel stands within its tick is unknown: q^2 / 12 per wheel, q = one tick of travel, as
// variance q^2 / 24 on x and y and q^2 / (6 track^2) on yaw), so it is never zero; its twist
// covariance is the tick quantisation of the velocities and the lateral slip variance. The
// localization pose carries the back end's covariance (slam::LocalizationBackend::poseCovariance).
#pragma once

#include <map>
#include <memory>
#include <string>

#include "core/params.h"
#include "core/time.h"
#include "estimation/wheel_odometry.h"
#include "io/ros_bag.h"
#include "scenario/run_observer.h"

namespace carbench::slam {
class LocalizationStage;
}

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
// tf2_msgs/TFMessage: map -> odom (the localization's; identity without one) and odom ->
// base_link (the estimate the scorer samples), on the scoring grid.
inline constexpr const char* kTf = "/tf";
// tf2_msgs/TFMessage: base_link -> laser, imu_link, jp61_link (latched).
inline constexpr const char* kTfStatic = "/tf_static";
// geometry_msgs/PoseWithCovarianceStamped, frame map: the map-frame pose of base_link the
// localization gives the stack (map -> odom composed with odom -> base_link), on the scoring
// grid; /amcl_pose with localization.type amcl, /slam_pose with slam.
inline constexpr const char* kAmclPose = "/amcl_pose";
inline constexpr const char* kSlamPose = "/slam_pose";
// nav_msgs/OccupancyGrid (latched): AMCL's known map at the first step, SLAM's map at the end.
inline constexpr const char* kMap = "/map";
// rosgraph_msgs/Clock: simulated time at 100 Hz (the rate of `rosbag play --clock`), from 10 ms.
inline constexpr const char* kClock = "/clock";
// nav_msgs/Path: the reference, poses stamped with their reference time.
inline constexpr const char* kPath = "/path";
// std_msgs/String: JSON with the scenario, seed, status, the scored window and the effective
// configuration ("config", the run's config.json: `carbench score` takes its path from it).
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
  void writeOnce(core::Nanos now, const scenario::StackView& stack);
  void writeState(core::Nanos now, const sim::Simulator& sim, const scenario::StackView& stack);
  void writeMap(core::Nanos now, const slam::LocalizationStage& stage);
  void writeWheelOdometry(core::Nanos t);

  std::string path_;
  std::unique_ptr<BagWriter> writer_;
  std::unique_ptr<estimation::WheelOdometry> wheel_odometry_;
  Eigen::Matrix3d wheel_resolution_cov_ = Eigen::Matrix3d::Zero();
  core::PeriodicSchedule before_start_, after_start_, clock_;
  core::Nanos start_delay_ = 0;
  double cmd_latency_s_ = 0.0;
  std::string localization_type_;  // "none", "slam", "amcl"
  const char* pose_topic_ = nullptr;
  const slam::LocalizationStage* stage_ = nullptr;  // from the views, for the SLAM map at the end
  bool once_written_ = false;
  core::Json config_;
  TfRecord statics_;      // written at the first step
  PathRecord reference_;  // likewise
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
