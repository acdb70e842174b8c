#include "io/bag_replay.h"

#include <algorithm>
#include <cmath>
#include <deque>

#include <fmt/format.h>

#include "core/angles.h"
#include "core/error.h"
#include "core/time.h"
#include "estimation/estimator.h"
#include "io/bag_recorder.h"
#include "io/bag_scans.h"
#include "io/ros_bag.h"

namespace carbench::io {

namespace {

// A recorded message at its bag (delivery) time: a sensor message, or a command at its control
// tick.
struct Item {
  core::Nanos t;
  bool command;
  core::SensorMessage msg;
  core::Twist cmd;
};

// The sensor and command topics of `o` that the bag has; one of joints and IMU is needed.
std::vector<std::string> replayTopics(const std::map<std::string, TopicInfo>& info, const ReplayOptions& o) {
  std::vector<std::string> wanted;
  for (const auto* t : {&o.joint_topic, &o.imu_topic, &o.jp61_topic, &o.scan_topic, &o.cmd_topic}) {
    if (info.count(*t) > 0) wanted.push_back(*t);
  }
  if (info.count(o.joint_topic) == 0 && info.count(o.imu_topic) == 0) {
    throw core::ConfigError(fmt::format("{}: neither {} nor {} is in the bag: nothing to replay", o.bag, o.joint_topic, o.imu_topic));
  }
  return wanted;
}

core::WheelEncoders encoders(const JointStateRecord& js, const ReplayOptions& o, int tpr) {
  auto index = [&](const std::string& name) {
    auto it = std::find(js.name.begin(), js.name.end(), name);
    if (it == js.name.end()) throw core::ConfigError(fmt::format("{}: {}: joint {} not in the message", o.bag, o.joint_topic, name));
    return static_cast<std::size_t>(it - js.name.begin());
  };
  core::WheelEncoders e;
  e.stamp = js.stamp;
  e.ticks_per_rev = tpr;
  const std::size_t idx[2] = {index(o.left_joint), index(o.right_joint)};
  for (int w = 0; w < 2; ++w) {
    e.position[w] = js.position.at(idx[w]);
    e.velocity[w] = idx[w] < js.velocity.size() ? js.velocity[idx[w]] : 0.0;
    e.ticks[w] = std::llround(e.position[w] * tpr / (2.0 * core::kPi));
  }
  return e;
}

core::Imu imuOf(const ImuRecord& imu) {
  core::Imu i;
  i.stamp = imu.stamp;
  i.angular_velocity = imu.angular_velocity;
  i.linear_acceleration = imu.linear_acceleration;
  i.angular_velocity_variance = imu.angular_velocity_covariance[0];
  i.linear_acceleration_variance = imu.linear_acceleration_covariance[0];
  return i;
}

// The JP61 yaw unwrapped into the accumulated angle the sensor reports.
class YawUnwrapper {
 public:
  core::YawAngle next(const ImuRecord& imu) {
    const double yaw = yawOf(imu.orientation);
    accumulated_ = have_yaw_ ? accumulated_ + core::angleDiff(yaw, last_yaw_) : yaw;
    have_yaw_ = true;
    last_yaw_ = yaw;
    return core::YawAngle{imu.stamp, core::Frame::kJp61, accumulated_, imu.orientation_covariance[8]};
  }

 private:
  bool have_yaw_ = false;
  double last_yaw_ = 0.0, accumulated_ = 0.0;
};

// The wanted topics' messages as sensor messages and commands, in time order.
std::vector<Item> replayItems(const ReplayOptions& o, const std::vector<std::string>& wanted, int tpr, double cmd_latency) {
  std::vector<Item> items;
  YawUnwrapper jp61;
  for (const auto& m : readBag(o.bag, wanted)) {
    const core::Nanos t = m.time_ns <= 1 ? 0 : m.time_ns;  // the writer stores t = 0 as 1 ns
    if (m.topic == o.cmd_topic) {
      const auto& r = std::get<TwistRecord>(m.payload);
      items.push_back({t - core::toNanos(cmd_latency), true, {}, {core::toSeconds(t), r.linear.x(), r.angular.z()}});
    } else if (const auto* js = std::get_if<JointStateRecord>(&m.payload)) {
      items.push_back({t, false, encoders(*js, o, tpr), {}});
    } else if (const auto* imu = std::get_if<ImuRecord>(&m.payload)) {
      if (m.topic == o.jp61_topic) {
        items.push_back({t, false, jp61.next(*imu), {}});
      } else {
        items.push_back({t, false, imuOf(*imu), {}});
      }
    } else if (const auto* scan = std::get_if<ScanRecord>(&m.payload)) {
      items.push_back({t, false, toLaserScan(*scan), {}});
    }
  }
  std::stable_sort(items.begin(), items.end(), [](const Item& a, const Item& b) { return a.t < b.t; });
  return items;
}

// The scenario's estimator fed `items` on the runner's schedule.
ReplayResult runEstimator(const scenario::Scenario& sc, std::vector<Item>& items) {
  const estimation::CarNominal nominal{sc.sim.car.geometry.wheel_radius_m, sc.sim.car.geometry.track_m,
                                       sc.sim.encoders.ticks_per_rev};
  auto estimator = estimation::makeEstimator(&sc.estimator, sc.source, nominal);
  estimator->reset({sc.sim.world.start_x_m, sc.sim.world.start_y_m, sc.sim.world.start_yaw_rad}, 0.0);
  core::PeriodicSchedule tick(sc.estimator_timing.rate_hz, sc.estimator_timing.phase_s);
  const core::Nanos latency = core::toNanos(sc.estimator_timing.latency_s);
  ReplayResult out;
  std::deque<std::pair<core::Nanos, core::Odometry>> published;
  const core::Nanos end = items.empty() ? 0 : items.back().t;
  std::vector<core::SensorMessage> inbox;
  std::size_t next = 0;
  // Physics-step resolution as in the runner: within one instant, deliveries, then the
  // estimator tick, then commands.
  const core::Nanos step = core::toNanos(sc.sim.physics.timestep_s);
  for (core::Nanos now = step; now <= end + step; now += step) {
    std::vector<core::Twist> commands;
    while (next < items.size() && items[next].t <= now) {
      if (items[next].command) {
        commands.push_back(items[next].cmd);
      } else {
        inbox.push_back(std::move(items[next].msg));
        ++out.messages;
      }
      ++next;
    }
    if (tick.due(now)) {
      while (tick.due(now)) tick.advance();
      for (const auto& m : inbox) estimation::deliver(*estimator, m);
      inbox.clear();
      published.emplace_back(now + latency, estimator->estimate(core::toSeconds(now)));
    }
    while (!published.empty() && published.front().first <= now) {
      out.estimates.push_back(published.front().second);
      published.pop_front();
    }
    for (const auto& c : commands) estimator->onCommand(c);
  }
  return out;
}

}  // namespace

ReplayResult replayBag(const scenario::Scenario& sc, const ReplayOptions& o) {
  const auto info = bagTopics(o.bag);
  const core::Json run_info = runInfo(info, o.bag);
  const double cmd_latency = run_info.is_object() && run_info.contains("cmd_latency_s") ? run_info["cmd_latency_s"].get<double>() : 0.0;
  const std::vector<std::string> wanted = replayTopics(info, o);
  std::vector<Item> items = replayItems(o, wanted, sc.sim.encoders.ticks_per_rev, cmd_latency);
  return runEstimator(sc, items);
}

}  // namespace carbench::io
