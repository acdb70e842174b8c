#include "estimation/jp61_fusion.h"

#include <algorithm>
#include <cmath>

#include "core/angles.h"

namespace carbench::estimation {

double adaptiveOdomWeight(double v, double omega, const Jp61Weights& w) {
  if (std::abs(v) < w.static_speed_mps && std::abs(omega) < w.static_rate_rps) return w.alpha_static;
  if (std::abs(omega) > w.turn_rate_rps) return w.alpha_turning;
  return w.alpha_default;
}

double fuseYaw(double yaw_jp61, double yaw_odom, double alpha_odom) {
  return core::wrapAngle(yaw_jp61 + alpha_odom * core::angleDiff(yaw_odom, yaw_jp61));
}

void Jp61ZeroPoint::reset() { *this = Jp61ZeroPoint(); }

void Jp61ZeroPoint::addStill(double stamp, double reading, double reference_yaw) {
  if (calibrated_) return;
  const double diff = reading - reference_yaw;
  if (count_ == 0) {
    first_stamp_ = stamp;
    first_diff_ = diff;
  }
  sum_dev_ += core::angleDiff(diff, first_diff_);
  last_stamp_ = stamp;
  ++count_;
}

void Jp61ZeroPoint::finish() {
  if (calibrated_ || count_ == 0) return;
  offset_ = first_diff_ + sum_dev_ / count_;
  calibrated_ = true;
}

void Jp61ZeroPoint::calibrateFrom(double reading, double reference_yaw) {
  offset_ = reading - reference_yaw;
  calibrated_ = true;
}

double Jp61ZeroPoint::worldYaw(double reading) const { return core::wrapAngle(reading - offset_); }

void YawHistory::push(double stamp, double yaw, double omega) {
  if (!entries_.empty() && stamp < entries_.back().stamp) stamp = entries_.back().stamp;
  entries_.push_back({stamp, yaw, omega});
  while (entries_.size() > 2 && entries_.front().stamp < stamp - length_s_) entries_.pop_front();
}

std::optional<double> YawHistory::at(double stamp) const {
  if (entries_.empty() || stamp < entries_.front().stamp) return std::nullopt;
  const Entry& last = entries_.back();
  if (stamp >= last.stamp) return core::wrapAngle(last.yaw + last.omega * (stamp - last.stamp));
  // First entry with a stamp after `stamp`; its predecessor is at or before it.
  const auto it = std::upper_bound(entries_.begin(), entries_.end(), stamp,
                                   [](double s, const Entry& e) { return s < e.stamp; });
  const Entry& b = *it;
  const Entry& a = *(it - 1);
  const double span = b.stamp - a.stamp;
  const double f = span > 0.0 ? (stamp - a.stamp) / span : 1.0;
  return core::wrapAngle(a.yaw + f * core::angleDiff(b.yaw, a.yaw));
}

void YawHistory::shift(double stamp, double dyaw) {
  for (auto it = entries_.rbegin(); it != entries_.rend() && it->stamp >= stamp; ++it) {
    it->yaw = core::wrapAngle(it->yaw + dyaw);
  }
}

}  // namespace carbench::estimation
