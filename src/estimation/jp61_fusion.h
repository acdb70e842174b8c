// Pieces of the JP61 yaw fusion: zero-point calibration, the field practice's adaptive
// weighting, and a short history of estimated yaw to compare a delayed reading with the
// estimate at the reading's own stamp. All angles in rad; the JP61 reports an accumulated,
// unwrapped angle with an unknown zero point, every comparison here goes through angleDiff.
#pragma once

#include <optional>

#include "core/sliding_queue.h"

namespace carbench::estimation {

// The field practice's weight of odometry yaw against the JP61, alpha_odom in [0, 1]:
// nearly static (|v| < static_speed_mps and |omega| < static_rate_rps) -> alpha_static
// (trust the JP61); turning faster than turn_rate_rps -> alpha_turning (trust odometry);
// otherwise alpha_default.
struct Jp61Weights {
  double alpha_static = 0.1;
  double alpha_turning = 0.8;
  double alpha_default = 0.5;
  double turn_rate_rps = 0.3;
  double static_speed_mps = 0.01;
  double static_rate_rps = 0.02;
};
double adaptiveOdomWeight(double v, double omega, const Jp61Weights& w);

// yaw_fused = yaw_jp61 + alpha_odom * angleDiff(yaw_odom, yaw_jp61), wrapped to [-pi, pi):
// a blend on the circle, continuous across the +-pi seam.
double fuseYaw(double yaw_jp61, double yaw_odom, double alpha_odom);

// The JP61's zero point: the offset c with world yaw = reading - c (so c = zero - initial
// yaw). While the car stands still, each sample contributes reading - (estimated yaw at its
// stamp); their mean (taken as differences to the first, so it is unaffected by 2 pi jumps in
// the reference) is c. With the car still at the initial pose this is exactly "average the
// unwrapped readings, then yaw = reading - zero + initial yaw".
class Jp61ZeroPoint {
 public:
  void reset();
  void addStill(double stamp, double reading, double reference_yaw);
  // Ends the calibration with the samples so far (no-op without samples).
  void finish();
  // Calibrates from one reading against the reference: for a car that moves before any
  // still sample arrived.
  void calibrateFrom(double reading, double reference_yaw);

  bool calibrated() const { return calibrated_; }
  int samples() const { return count_; }
  // Time between the first and the last still sample, s.
  double span() const { return count_ > 0 ? last_stamp_ - first_stamp_ : 0.0; }
  double offset() const { return offset_; }
  // The reading as a world-frame yaw, wrapped.
  double worldYaw(double reading) const;

 private:
  bool calibrated_ = false;
  int count_ = 0;
  double first_stamp_ = 0.0, last_stamp_ = 0.0;
  double first_diff_ = 0.0;  // reading - reference of the first sample
  double sum_dev_ = 0.0;     // sum of angleDiff(diff_i, first_diff)
  double offset_ = 0.0;
};

// Estimated yaw over the last `length_s`: (stamp, yaw, omega) after every update, stamps
// non-decreasing.
class YawHistory {
 public:
  explicit YawHistory(double length_s = 0.5) : length_s_(length_s) {}
  void clear() { entries_.clear(); }
  void push(double stamp, double yaw, double omega);
  // Yaw at `stamp`: interpolated on the circle between entries, extrapolated with the newest
  // omega beyond the newest entry; nothing before the oldest entry or when empty.
  std::optional<double> at(double stamp) const;
  // Adds `dyaw` to every entry at or after `stamp` (a correction applied now also holds for
  // the estimate since the reading it came from).
  void shift(double stamp, double dyaw);
  std::size_t size() const { return entries_.size(); }

 private:
  struct Entry {
    double stamp, yaw, omega;
  };
  double length_s_;
  core::SlidingQueue<Entry> entries_;
};

}  // namespace carbench::estimation
