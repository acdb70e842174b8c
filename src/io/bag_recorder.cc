#include "io/bag_recorder.h"

#include <cmath>

#include <fmt/format.h>

#include "core/error.h"
#include "core/params.h"
#include "scenario/runner.h"
#include "scenario/scenario.h"
#include "sim/simulator.h"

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

// x, y, yaw covariance into a 6x6 ROS covariance (x y z roll pitch yaw); the unused z, roll and
// pitch get a large variance, as two_d_mode publishers do.
Covariance6 planarCovariance(const Eigen::Matrix3d& c) {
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

void BagRecorder::onStart(const scenario::Scenario& sc, const sim::Simulator& sim, const core::Path& path) {
  writer_ = std::make_unique<BagWriter>(path_);
  counts_.clear();
  const double rate = sc.scoring.sample_rate_hz;
  start_delay_ = core::toNanos(sc.controller_timing.start_delay_s);
  // Truth and tf on the scorer's own grid (phase = start delay), so a bag scores exactly like the
  // run; before the start delay on the same rate from t = 0.
  before_start_ = core::PeriodicSchedule(rate, 0.0);
  after_start_ = core::PeriodicSchedule(rate, sc.controller_timing.start_delay_s);
  cmd_latency_s_ = sc.controller_timing.compute_latency_s;

  const estimation::CarNominal nominal{sc.sim.car.geometry.wheel_radius_m, sc.sim.car.geometry.track_m,
                                       sc.sim.encoders.ticks_per_rev};
  wheel_odometry_ = std::make_unique<estimation::WheelOdometry>(nominal, estimation::WheelOdometryParams{}.wheel_variance_per_m);
  wheel_odometry_->reset({sc.sim.world.start_x_m, sc.sim.world.start_y_m, sc.sim.world.start_yaw_rad}, 0.0);

  const auto mounts = sim.params().mounts();
  TfRecord statics;
  statics.transforms = {mountTransform(mounts.lidar, core::frameName(core::Frame::kLaser)),
                        mountTransform(mounts.imu, core::frameName(core::Frame::kImu)),
                        mountTransform(mounts.jp61, core::frameName(core::Frame::kJp61))};
  writer_->write(topics::kTfStatic, 0, statics, /*latched=*/true);
  ++counts_[topics::kTfStatic];

  PathRecord p;
  p.frame = "map";
  for (const auto& pt : path.points) p.poses.push_back({pt.t, "map", Eigen::Vector3d(pt.x, pt.y, 0.0), yawQuaternion(pt.yaw)});
  put(topics::kPath, 0, p);
}

void BagRecorder::onStep(const sim::Simulator& sim, const scenario::StackView& stack) {
  const core::Nanos now = sim.now();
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
  if (!due) return;
  const core::GroundTruth gt = sim.truth();
  put(topics::kGroundTruth, now, truthRecord(gt));
  TfRecord tf;
  tf.transforms.push_back(planarTransform(gt.stamp, "map", "odom", stack.map_to_odom));
  if (stack.estimate != nullptr) tf.transforms.push_back(planarTransform(gt.stamp, "odom", "base_link", stack.estimate->pose));
  put(topics::kTf, now, tf);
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
    if (wheel_odometry_ && wheel_odometry_->update(*enc)) {
      core::Odometry o;
      o.stamp = wheel_odometry_->stamp();
      o.pose = wheel_odometry_->pose();
      o.linear_x = wheel_odometry_->twist().v;
      o.angular_z = wheel_odometry_->twist().omega;
      o.pose_covariance = wheel_odometry_->poseCovariance();
      o.twist_covariance = wheel_odometry_->twistCovariance();
      put(topics::kWheelOdom, t, toRecord(o));
    }
  }
  // Ground-truth messages are not recorded here: onStep writes the truth on the scoring grid.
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
                  {"cmd_latency_s", cmd_latency_s_}};
  if (!result.trajectory.empty()) {
    info["track_start_s"] = result.trajectory.front().t;
    info["track_end_s"] = result.trajectory.back().t;
  }
  writer_->write(topics::kRunInfo, nanos(result.sim_time_s), StringRecord{info.dump()}, /*latched=*/true);
  ++counts_[topics::kRunInfo];
  writer_->close();
  writer_.reset();
}

}  // namespace carbench::io
