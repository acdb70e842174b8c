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

ReplayResult replayBag(const scenario::Scenario& sc, const ReplayOptions& o) {
  const auto info = bagTopics(o.bag);
  double cmd_latency = 0.0;
  if (info.count(topics::kRunInfo) > 0) {
    const auto msgs = readBag(o.bag, {topics::kRunInfo});
    if (const auto* rec = std::get_if<StringRecord>(&msgs.back().payload)) {
      const core::Json j = core::Json::parse(rec->data, nullptr, false);
      if (j.is_object() && j.contains("cmd_latency_s")) cmd_latency = j["cmd_latency_s"].get<double>();
    }
  }
  std::vector<std::string> wanted;
  for (const auto* t : {&o.joint_topic, &o.imu_topic, &o.jp61_topic, &o.scan_topic, &o.cmd_topic}) {
    if (info.count(*t) > 0) wanted.push_back(*t);
  }
  if (info.count(o.joint_topic) == 0 && info.count(o.imu_topic) == 0) {
    throw core::ConfigError(fmt::format("{}: neither {} nor {} is in the bag: nothing to replay", o.bag, o.joint_topic, o.imu_topic));
  }
  const int tpr = sc.sim.encoders.ticks_per_rev;
  struct Item {
    core::Nanos t;
    bool command;
    core::SensorMessage msg;
    core::Twist cmd;
  };
  std::vector<Item> items;
  bool have_yaw = false;
  double last_yaw = 0.0, accumulated = 0.0;
  for (const auto& m : readBag(o.bag, wanted)) {
    const core::Nanos t = m.time_ns <= 1 ? 0 : m.time_ns;  // the writer stores t = 0 as 1 ns
    if (m.topic == o.cmd_topic) {
      const auto& r = std::get<TwistRecord>(m.payload);
      items.push_back({t - core::toNanos(cmd_latency), true, {}, {core::toSeconds(t), r.linear.x(), r.angular.z()}});
    } else if (const auto* js = std::get_if<JointStateRecord>(&m.payload)) {
      auto index = [&](const std::string& name) {
        auto it = std::find(js->name.begin(), js->name.end(), name);
        if (it == js->name.end()) throw core::ConfigError(fmt::format("{}: {}: joint {} not in the message", o.bag, o.joint_topic, name));
        return static_cast<std::size_t>(it - js->name.begin());
      };
      core::WheelEncoders e;
      e.stamp = js->stamp;
      e.ticks_per_rev = tpr;
      const std::size_t idx[2] = {index(o.left_joint), index(o.right_joint)};
      for (int w = 0; w < 2; ++w) {
        e.position[w] = js->position.at(idx[w]);
        e.velocity[w] = idx[w] < js->velocity.size() ? js->velocity[idx[w]] : 0.0;
        e.ticks[w] = std::llround(e.position[w] * tpr / (2.0 * core::kPi));
      }
      items.push_back({t, false, e, {}});
    } else if (const auto* imu = std::get_if<ImuRecord>(&m.payload)) {
      if (m.topic == o.jp61_topic) {
        const double yaw = yawOf(imu->orientation);
        accumulated = have_yaw ? accumulated + core::angleDiff(yaw, last_yaw) : yaw;
        have_yaw = true;
        last_yaw = yaw;
        items.push_back({t, false, core::YawAngle{imu->stamp, core::Frame::kJp61, accumulated, imu->orientation_covariance[8]}, {}});
      } else {
        core::Imu i;
        i.stamp = imu->stamp;
        i.angular_velocity = imu->angular_velocity;
        i.linear_acceleration = imu->linear_acceleration;
        i.angular_velocity_variance = imu->angular_velocity_covariance[0];
        i.linear_acceleration_variance = imu->linear_acceleration_covariance[0];
        items.push_back({t, false, i, {}});
      }
    } else if (const auto* scan = std::get_if<ScanRecord>(&m.payload)) {
      items.push_back({t, false, toLaserScan(*scan), {}});
    }
  }
  std::stable_sort(items.begin(), items.end(), [](const Item& a, const Item& b) { return a.t < b.t; });

  const estimation::CarNominal nominal{sc.sim.car.geometry.wheel_radius_m, sc.sim.car.geometry.track_m, tpr};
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

}  // namespace carbench::io
