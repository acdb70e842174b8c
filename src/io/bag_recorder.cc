#include "io/bag_recorder.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include <fmt/format.h>

#include "core/error.h"
#include "core/params.h"
#include "estimation/estimator.h"
#include "scenario/runner.h"
#include "scenario/scenario.h"
#include "sim/simulator.h"
#include "slam/localization.h"

namespace carbench::io {

Eigen::Quaterniond yawQuaternion(double yaw) { return Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ())); }

double yawOf(const Eigen::Quaterniond& q) {
  // The same expression the simulator uses for the planar yaw of the true pose.
  const Eigen::Matrix3d r = q.normalized().toRotationMatrix();
  return std::atan2(r(1, 0), r(0, 0));
}

core::Pose2 planarPose(const OdometryRecord& r) { return {r.position.x(), r.position.y(), yawOf(r.orientation)}; }

void requireTopic(const std::map<std::string, TopicInfo>& info, const std::string& bag, const std::string& topic,
                  const char* type, const char* option) {
  auto it = info.find(topic);
  if (option == nullptr) {
    if (it == info.end()) throw core::ConfigError(fmt::format("{}: topic {} is not in the bag", bag, topic));
    if (it->second.type != type) {
      throw core::ConfigError(fmt::format("{}: topic {} is {}, expected {}", bag, topic, it->second.type, type));
    }
    return;
  }
  if (it == info.end()) throw core::ConfigError(fmt::format("{}: {} {}: topic not in the bag", bag, option, topic));
  if (it->second.type != type) {
    throw core::ConfigError(fmt::format("{}: {} {}: has type {}, expected {}", bag, option, topic, it->second.type, type));
  }
}

core::Json runInfo(const std::map<std::string, TopicInfo>& info, const std::string& bag) {
  if (info.count(topics::kRunInfo) == 0) return nullptr;
  const auto msgs = readBag(bag, {topics::kRunInfo});
  const auto* rec = std::get_if<StringRecord>(&msgs.back().payload);
  if (rec == nullptr) return nullptr;
  core::Json j = core::Json::parse(rec->data, nullptr, false);
  return j.is_object() ? j : core::Json(nullptr);
}

namespace {

// x, y, yaw covariance into a 6x6 ROS covariance (x y z roll pitch yaw), made exactly symmetric;
// the unused z, roll and pitch get a large variance, as two_d_mode publishers do.
Covariance6 planarCovariance(const Eigen::Matrix3d& c_in) {
  const Eigen::Matrix3d c = 0.5 * (c_in + c_in.transpose());
  Covariance6 out{};
  const int idx[3] = {0, 1, 5};
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) out[static_cast<std::size_t>(idx[i] * 6 + idx[j])] = c(i, j);
  }
  for (int k : {2, 3, 4}) out[static_cast<std::size_t>(k * 7)] = 1e6;
  return out;
}

Eigen::Quaterniond mountRotation(const sim::MountParams& m) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(m.yaw_rad, Eigen::Vector3d::UnitZ()) *
                            Eigen::AngleAxisd(m.pitch_rad, Eigen::Vector3d::UnitY()) *
                            Eigen::AngleAxisd(m.roll_rad, Eigen::Vector3d::UnitX()));
}

TransformRecord mountTransform(const sim::MountParams& m, const char* child) {
  return {0.0, "base_link", child, Eigen::Vector3d(m.x_m, m.y_m, m.z_m), mountRotation(m)};
}

TransformRecord planarTransform(double stamp, const char* parent, const char* child, const core::Pose2& p) {
  return {stamp, parent, child, Eigen::Vector3d(p.x, p.y, 0.0), yawQuaternion(p.yaw)};
}

OdometryRecord truthRecord(const core::GroundTruth& gt) {
  OdometryRecord r;
  r.stamp = gt.stamp;
  r.frame = "map";
  r.child_frame = "base_link";
  r.position = gt.position;
  r.orientation = gt.orientation;
  r.linear = gt.linear_velocity;
  r.angular = gt.angular_velocity;
  return r;
}

core::Nanos nanos(double t) { return core::toNanos(t); }

}  // namespace

OdometryRecord toRecord(const core::Odometry& o) {
  OdometryRecord r;
  r.stamp = o.stamp;
  r.frame = core::frameName(o.frame);
  r.child_frame = core::frameName(o.child_frame);
  r.position = Eigen::Vector3d(o.pose.x, o.pose.y, 0.0);
  r.orientation = yawQuaternion(o.pose.yaw);
  r.pose_covariance = planarCovariance(o.pose_covariance);
  r.linear = Eigen::Vector3d(o.linear_x, o.linear_y, 0.0);
  r.angular = Eigen::Vector3d(0.0, 0.0, o.angular_z);
  r.twist_covariance = planarCovariance(o.twist_covariance);
  return r;
}

BagRecorder::BagRecorder(std::string path) : path_(std::move(path)) {}
BagRecorder::~BagRecorder() = default;

template <class R>
void BagRecorder::put(const char* topic, core::Nanos t, const R& record) {
  if (!writer_) return;
  writer_->write(topic, t, record);
  ++counts_[topic];
}

namespace {

// The wheel odometry's variance per metre: the scenario estimator's when it has one.
double wheelVariancePerM(const scenario::Scenario& sc) {
  const core::Json* e = sc.resolved.is_object() && sc.resolved.contains("estimator") ? &sc.resolved["estimator"] : nullptr;
  if (e != nullptr && e->contains("wheel_variance_per_m")) return (*e)["wheel_variance_per_m"].get<double>();
  return estimation::WheelOdometryParams{}.wheel_variance_per_m;
}

// The encoders' resolution as a pose covariance (see bag_recorder.h): each wheel's position
// within its tick is uniform over one tick of travel q.
Eigen::Matrix3d resolutionCovariance(const estimation::CarNominal& car) {
  const double q = 2.0 * M_PI * car.wheel_radius_m / std::max(1, car.ticks_per_rev);
  const double wheel_var = q * q / 12.0;
  return Eigen::Vector3d(0.5 * wheel_var, 0.5 * wheel_var, 2.0 * wheel_var / (car.track_m * car.track_m)).asDiagonal();
}

}  // namespace

void BagRecorder::onStart(const scenario::Scenario& sc, const sim::Simulator& sim, const core::Path& path) {
  writer_ = std::make_unique<BagWriter>(path_);
  counts_.clear();
  const double rate = sc.scoring.sample_rate_hz;
  start_delay_ = core::toNanos(sc.controller_timing.start_delay_s);
  // Truth and tf on the scorer's own grid (phase = start delay), so a bag scores exactly like the
  // run; before the start delay on the same rate from one period after t = 0.
  before_start_ = core::PeriodicSchedule(rate, 1.0 / rate);
  after_start_ = core::PeriodicSchedule(rate, sc.controller_timing.start_delay_s);
  clock_ = core::PeriodicSchedule(100.0, 0.01);
  cmd_latency_s_ = sc.controller_timing.compute_latency_s;
  localization_type_ = sc.localization.value("type", "none");
  pose_topic_ = localization_type_ == "amcl" ? topics::kAmclPose : localization_type_ == "slam" ? topics::kSlamPose : nullptr;
  stage_ = nullptr;
  once_written_ = false;
  config_ = sc.resolved;

  const estimation::CarNominal nominal{sc.sim.car.geometry.wheel_radius_m, sc.sim.car.geometry.track_m,
                                       sc.sim.encoders.ticks_per_rev};
  wheel_odometry_ = std::make_unique<estimation::WheelOdometry>(nominal, wheelVariancePerM(sc));
  wheel_odometry_->reset({sc.sim.world.start_x_m, sc.sim.world.start_y_m, sc.sim.world.start_yaw_rad}, 0.0);
  wheel_resolution_cov_ = resolutionCovariance(nominal);

  const auto mounts = sim.params().mounts();
  statics_.transforms = {mountTransform(mounts.lidar, core::frameName(core::Frame::kLaser)),
                         mountTransform(mounts.imu, core::frameName(core::Frame::kImu)),
                         mountTransform(mounts.jp61, core::frameName(core::Frame::kJp61))};
  reference_ = PathRecord{};
  reference_.frame = "map";
  for (const auto& pt : path.points) {
    reference_.poses.push_back({pt.t, "map", Eigen::Vector3d(pt.x, pt.y, 0.0), yawQuaternion(pt.yaw)});
  }
}

// The messages that describe the whole run, at the first physics step (never at t = 0).
void BagRecorder::writeOnce(core::Nanos now, const scenario::StackView& stack) {
  const double t = core::toSeconds(now);
  for (auto& tr : statics_.transforms) tr.stamp = t;
  writer_->write(topics::kTfStatic, now, statics_, /*latched=*/true);
  ++counts_[topics::kTfStatic];
  reference_.stamp = t;
  put(topics::kPath, now, reference_);
  if (localization_type_ == "amcl" && stack.localization != nullptr) writeMap(now, *stack.localization);
  once_written_ = true;
}

void BagRecorder::writeMap(core::Nanos now, const slam::LocalizationStage& stage) {
  const core::OccupancyGrid grid = stage.map();
  if (grid.width <= 0 || grid.height <= 0) return;
  OccupancyGridRecord r;
  r.stamp = core::toSeconds(now);
  r.frame = "map";
  r.resolution = static_cast<float>(grid.resolution);
  r.width = static_cast<std::uint32_t>(grid.width);
  r.height = static_cast<std::uint32_t>(grid.height);
  r.origin_position = Eigen::Vector3d(grid.origin.x, grid.origin.y, 0.0);
  r.origin_orientation = yawQuaternion(grid.origin.yaw);
  r.data = grid.data;
  writer_->write(topics::kMap, now, r, /*latched=*/true);
  ++counts_[topics::kMap];
}

// Truth, tf and the localization pose at one instant of the scoring grid. odom -> base_link is
// the estimate the scorer samples (the estimator's at this instant), and map -> odom is the
// localization's, so the pose topic is exactly map -> odom * odom -> base_link.
void BagRecorder::writeState(core::Nanos now, const sim::Simulator& sim, const scenario::StackView& stack) {
  const core::GroundTruth gt = sim.truth();
  put(topics::kGroundTruth, now, truthRecord(gt));
  const double t = core::toSeconds(now);
  std::optional<core::Pose2> odom_pose;
  if (stack.estimator != nullptr) odom_pose = stack.estimator->estimate(t).pose;
  else if (stack.estimate != nullptr) odom_pose = stack.estimate->pose;
  TfRecord tf;
  tf.transforms.push_back(planarTransform(t, "map", "odom", stack.map_to_odom));
  if (odom_pose) tf.transforms.push_back(planarTransform(t, "odom", "base_link", *odom_pose));
  put(topics::kTf, now, tf);
  if (stack.localization == nullptr || pose_topic_ == nullptr || !odom_pose) return;
  const core::Pose2 map_pose = stack.map_to_odom.compose(*odom_pose);
  PoseWithCovarianceRecord p;
  p.stamp = t;
  p.frame = "map";
  p.position = Eigen::Vector3d(map_pose.x, map_pose.y, 0.0);
  p.orientation = yawQuaternion(map_pose.yaw);
  p.covariance = planarCovariance(stack.localization->poseCovariance());
  put(pose_topic_, now, p);
}

void BagRecorder::onStep(const sim::Simulator& sim, const scenario::StackView& stack) {
  if (!writer_) return;
  const core::Nanos now = sim.now();
  if (stack.localization != nullptr) stage_ = stack.localization;
  if (!once_written_) writeOnce(now, stack);
  if (clock_.due(now)) {
    while (clock_.due(now)) clock_.advance();
    put(topics::kClock, now, ClockRecord{core::toSeconds(now)});
  }
  bool due = false;
  if (now < start_delay_) {
    if (before_start_.due(now)) {
      while (before_start_.due(now)) before_start_.advance();
      due = true;
    }
  } else if (after_start_.due(now)) {
    while (after_start_.due(now)) after_start_.advance();
    due = true;
  }
  if (due) writeState(now, sim, stack);
}

void BagRecorder::onMessage(double t_delivered, const core::SensorMessage& message) {
  const core::Nanos t = nanos(t_delivered);
  if (const auto* scan = std::get_if<core::LaserScan>(&message)) {
    ScanRecord r;
    r.stamp = scan->stamp;
    r.frame = core::frameName(scan->frame);
    scanGeometry(r, *scan, [](float& to, double from) { to = static_cast<float>(from); });
    r.ranges = scan->ranges;
    put(topics::kScan, t, r);
  } else if (const auto* imu = std::get_if<core::Imu>(&message)) {
    ImuRecord r;
    r.stamp = imu->stamp;
    r.frame = core::frameName(imu->frame);
    r.orientation_covariance[0] = -1.0;  // REP-145: no orientation estimate
    r.angular_velocity = imu->angular_velocity;
    r.linear_acceleration = imu->linear_acceleration;
    for (std::size_t i : {0u, 4u, 8u}) {
      r.angular_velocity_covariance[i] = imu->angular_velocity_variance;
      r.linear_acceleration_covariance[i] = imu->linear_acceleration_variance;
    }
    put(topics::kImu, t, r);
  } else if (const auto* yaw = std::get_if<core::YawAngle>(&message)) {
    ImuRecord r;
    r.stamp = yaw->stamp;
    r.frame = core::frameName(yaw->frame);
    r.orientation = yawQuaternion(yaw->yaw);  // wraps the accumulated angle, as a quaternion must
    r.orientation_covariance = {1e6, 0, 0, 0, 1e6, 0, 0, 0, yaw->yaw_variance};
    r.angular_velocity_covariance[0] = -1.0;
    r.linear_acceleration_covariance[0] = -1.0;
    put(topics::kJp61, t, r);
  } else if (const auto* enc = std::get_if<core::WheelEncoders>(&message)) {
    JointStateRecord js;
    js.stamp = enc->stamp;
    js.name = {kLeftWheelJoint, kRightWheelJoint};
    js.position = {enc->position[0], enc->position[1]};
    js.velocity = {enc->velocity[0], enc->velocity[1]};
    put(topics::kJointStates, t, js);
    if (wheel_odometry_ && wheel_odometry_->update(*enc)) writeWheelOdometry(t);
  }
  // Ground-truth messages are not recorded here: onStep writes the truth on the scoring grid.
}

void BagRecorder::writeWheelOdometry(core::Nanos t) {
  core::Odometry o;
  o.stamp = wheel_odometry_->stamp();
  o.pose = wheel_odometry_->pose();
  o.linear_x = wheel_odometry_->twist().v;
  o.angular_z = wheel_odometry_->twist().omega;
  o.pose_covariance = wheel_odometry_->poseCovariance() + wheel_resolution_cov_;
  o.twist_covariance = wheel_odometry_->twistCovariance();
  put(topics::kWheelOdom, t, toRecord(o));
}

void BagRecorder::onEstimate(double t, const core::Odometry& estimate) { put(topics::kFiltered, nanos(t), toRecord(estimate)); }

void BagRecorder::onCommand(const core::Twist& command) {
  TwistRecord r;
  r.linear.x() = command.linear_x;
  r.angular.z() = command.angular_z;
  put(topics::kCmdVel, nanos(command.stamp), r);
}

void BagRecorder::onFinish(const scenario::RunResult& result) {
  if (!writer_) return;
  core::Json info{{"scenario", result.scenario},
                  {"seed", result.seed},
                  {"status", scenario::runStatusName(result.status)},
                  {"reason", result.reason},
                  {"cmd_latency_s", cmd_latency_s_},
                  {"config", config_}};
  if (!result.trajectory.empty()) {
    info["track_start_s"] = result.trajectory.front().t;
    info["track_end_s"] = result.trajectory.back().t;
  }
  // SLAM's map as optimized at the end (AMCL's known map was written at the first step).
  if (localization_type_ == "slam" && stage_ != nullptr) writeMap(nanos(result.sim_time_s), *stage_);
  writer_->write(topics::kRunInfo, nanos(result.sim_time_s), StringRecord{info.dump()}, /*latched=*/true);
  ++counts_[topics::kRunInfo];
  writer_->close();
  writer_.reset();
}

}  // namespace carbench::io
