#include "sim/driver.h"

#include <algorithm>
#include <cmath>

namespace carbench::sim {

Driver::Driver(const DriverParams& params, double nominal_radius_m, double nominal_track_m,
               double max_wheel_speed_radps)
    : params_(params),
      radius_(nominal_radius_m),
      track_(nominal_track_m),
      max_speed_(max_wheel_speed_radps),
      schedule_(params.rate_hz, params.phase_s) {}

void Driver::publish(const core::Twist& cmd) {
  in_transit_.emplace_back(core::toNanos(cmd.stamp + params_.transport_latency_s), cmd);
  ++published_;
}

WheelTargets Driver::toWheelTargets(const core::Twist& cmd) const {
  WheelTargets t;
  t.speed[0] = (cmd.linear_x - cmd.angular_z * track_ / 2.0) / radius_;
  t.speed[1] = (cmd.linear_x + cmd.angular_z * track_ / 2.0) / radius_;
  const double peak = std::max(std::abs(t.speed[0]), std::abs(t.speed[1]));
  if (peak > max_speed_) {
    if (params_.saturation == "scale") {
      for (double& s : t.speed) s *= max_speed_ / peak;
    } else {
      for (double& s : t.speed) s = std::clamp(s, -max_speed_, max_speed_);
    }
  }
  return t;
}

std::optional<WheelTargets> Driver::update(core::Nanos now) {
  // Transport keeps publish order; arrivals enter the subscriber queue.
  while (!in_transit_.empty() && in_transit_.front().first <= now) {
    queue_.push_back(in_transit_.front().second);
    in_transit_.pop_front();
    if (static_cast<int>(queue_.size()) > params_.queue_size) {
      queue_.pop_front();
      ++dropped_;
    }
  }
  if (!schedule_.due(now)) return std::nullopt;
  while (schedule_.due(now)) schedule_.advance();
  if (!queue_.empty()) {
    targets_ = toWheelTargets(queue_.front());
    age_sum_ += core::toSeconds(now) - queue_.front().stamp;
    queue_.pop_front();
    ++processed_;
    last_command_time_ = now;
    return targets_;
  }
  if (params_.cmd_timeout_s > 0.0 && last_command_time_ >= 0 &&
      now - last_command_time_ > core::toNanos(params_.cmd_timeout_s) && (targets_.speed[0] != 0.0 || targets_.speed[1] != 0.0)) {
    targets_ = WheelTargets{};
    return targets_;
  }
  return std::nullopt;
}

}  // namespace carbench::sim
