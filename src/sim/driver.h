// The motor driver board as the stack meets it: velocity commands (geometry_msgs/Twist) travel
// to it with a transport latency, wait in a subscriber queue of fixed size (the oldest is
// dropped when it is full; size 1 keeps only the newest, as a ROS subscriber with
// queue_size 1), and the driver takes one command per tick of its own loop (default 30 Hz),
// converting it to wheel-speed targets with the *nominal* geometry and saturating at the
// motor limit. No MuJoCo here: it is testable with hand-made commands.
#pragma once

#include <array>
#include <cstdint>
#include <deque>
#include <optional>
#include <string>

#include "core/messages.h"
#include "core/params.h"
#include "core/time.h"

namespace carbench::sim {

struct DriverParams {
  double rate_hz = 30.0;
  double phase_s = 0.0;
  double transport_latency_s = 0.03;
  int queue_size = 1;
  double cmd_timeout_s = 0.5;
  std::string saturation = "clip";

  template <class V>
  void visit(V& v) {
    v.num("rate_hz", rate_hz, {.unit = "Hz", .min = 1, .max = 1000, .doc = "driver loop rate; one queued command is taken per tick"});
    v.num("phase_s", phase_s, {.unit = "s", .min = 0, .max = 1, .doc = "time of the first driver tick"});
    v.num("transport_latency_s", transport_latency_s, {.unit = "s", .min = 0, .max = 2, .doc = "publish-to-queue delay (ROS topic, serial link)"});
    v.integer("queue_size", queue_size, {.unit = "msgs", .min = 1, .max = 1000, .doc = "subscriber queue; when full the oldest command is dropped"});
    v.num("cmd_timeout_s", cmd_timeout_s, {.unit = "s", .min = 0, .max = 100, .doc = "stop the wheels when no command arrived for this long (0: never)"});
    v.choice("saturation", saturation, {"clip", "scale"}, "clip each wheel at the limit (PWM), or scale both to keep the turn radius");
  }
};

struct WheelTargets {
  std::array<double, 2> speed{};  // rad/s, left and right
};

class Driver {
 public:
  Driver(const DriverParams& params, double nominal_radius_m, double nominal_track_m, double max_wheel_speed_radps);

  // A command published by the stack; it reaches the queue at cmd.stamp + transport latency.
  void publish(const core::Twist& cmd);
  // Advances to `now`: moves arrived commands into the queue and runs a driver tick if one is
  // due. Returns new wheel targets when the tick changed them.
  std::optional<WheelTargets> update(core::Nanos now);

  // Pure conversion with the nominal geometry and saturation (exposed for tests).
  WheelTargets toWheelTargets(const core::Twist& cmd) const;

  std::int64_t dropped() const { return dropped_; }
  std::int64_t processed() const { return processed_; }
  std::int64_t published() const { return published_; }
  // Mean time from a command's publication to the driver applying it, in s.
  double meanCommandAge() const { return processed_ > 0 ? age_sum_ / static_cast<double>(processed_) : 0.0; }
  const WheelTargets& targets() const { return targets_; }

 private:
  DriverParams params_;
  double radius_, track_, max_speed_;
  core::PeriodicSchedule schedule_;
  std::deque<std::pair<core::Nanos, core::Twist>> in_transit_;
  std::deque<core::Twist> queue_;
  WheelTargets targets_;
  core::Nanos last_command_time_ = -1;
  std::int64_t dropped_ = 0;
  std::int64_t processed_ = 0;
  std::int64_t published_ = 0;
  double age_sum_ = 0.0;
};

}  // namespace carbench::sim
